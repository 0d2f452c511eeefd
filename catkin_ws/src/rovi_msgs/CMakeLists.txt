cmake_minimum_required(VERSION 3.10)
project(rovi_msgs)

find_package(catkin REQUIRED COMPONENTS
  message_generation std_msgs geometry_msgs trajectory_msgs sensor_msgs actionlib_msgs)

add_message_files(DIRECTORY msg FILES
  ModelState.msg
  ModelStates.msg
  LinkState.msg
  JointTolerance.msg
  PhaseEvent.msg
  PoseEstimate.msg
)

add_service_files(DIRECTORY srv FILES
  SpawnModel.srv
  DeleteModel.srv
  GetModelState.srv
  SetModelState.srv
  GetLinkState.srv
  GetWorldProperties.srv
  Step.srv
  Capture.srv
  EstimatePose.srv
)

add_action_files(DIRECTORY action FILES
  FollowJointTrajectory.action
)

generate_messages(DEPENDENCIES std_msgs geometry_msgs trajectory_msgs sensor_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs trajectory_msgs sensor_msgs actionlib_msgs)
