cmake_minimum_required(VERSION 3.10)
project(rovi_msgs)

find_package(catkin REQUIRED COMPONENTS
  actionlib_msgs geometry_msgs message_generation sensor_msgs std_msgs trajectory_msgs)

add_message_files(DIRECTORY msg FILES
  JointTolerance.msg
  LinkState.msg
  ModelState.msg
  ModelStates.msg
  PhaseEvent.msg
  PoseEstimate.msg
  SceneObject.msg
)

add_service_files(DIRECTORY srv FILES
  Capture.srv
  DeleteModel.srv
  EstimatePose.srv
  GetLinkState.srv
  GetModelState.srv
  GetWorldProperties.srv
  PlanTrajectory.srv
  SetModelState.srv
  SetPlanningScene.srv
  SetSensorNoise.srv
  SpawnModel.srv
  Step.srv
)

add_action_files(DIRECTORY action FILES
  FollowJointTrajectory.action
)

generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs sensor_msgs std_msgs trajectory_msgs)

catkin_package(CATKIN_DEPENDS actionlib_msgs geometry_msgs message_runtime sensor_msgs std_msgs trajectory_msgs)
