cmake_minimum_required(VERSION 3.10)
project(wsg_50_common)

# The WSG50 ROS driver's types the workspace uses (github.com/nalt/wsg50-ros-pkg), with its field text.
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

add_message_files(DIRECTORY msg FILES
  Status.msg
)

add_service_files(DIRECTORY srv FILES
  Move.srv
)

generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)
