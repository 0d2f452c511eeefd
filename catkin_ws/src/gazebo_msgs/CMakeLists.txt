cmake_minimum_required(VERSION 3.10)
project(gazebo_msgs)

# Only the gazebo_msgs (noetic) types the workspace uses, with the upstream field text (equal md5sums).
find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation std_msgs)

add_message_files(DIRECTORY msg FILES
  ContactState.msg
  ContactsState.msg
  LinkState.msg
  LinkStates.msg
  ModelState.msg
  ModelStates.msg
)

add_service_files(DIRECTORY srv FILES
  DeleteModel.srv
  GetLinkProperties.srv
  GetLinkState.srv
  GetModelState.srv
  GetWorldProperties.srv
  SetLinkState.srv
  SetModelState.srv
  SpawnModel.srv
)

generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime std_msgs)
