cmake_minimum_required(VERSION 3.10)
project(controller_manager_msgs)

# ros_control noetic's controller_manager_msgs (Debian ships none), with the upstream field text (equal md5sums,
# pinned in test/test_md5.py), so that controller_manager's spawner, rqt_controller_manager and rosservice work.
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

add_message_files(DIRECTORY msg FILES
  ControllerState.msg
  ControllerStatistics.msg
  ControllersStatistics.msg
  HardwareInterfaceResources.msg
)

add_service_files(DIRECTORY srv FILES
  ListControllerTypes.srv
  ListControllers.srv
  LoadController.srv
  ReloadControllerLibraries.srv
  SwitchController.srv
  UnloadController.srv
)

generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)
