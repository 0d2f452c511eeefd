cmake_minimum_required(VERSION 3.10)
project(rovi_msgs)

# ROVI's own types only; the standard ones are control_msgs, gazebo_msgs and wsg_50_common (wire-compatible).
find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation std_msgs trajectory_msgs)

add_message_files(DIRECTORY msg FILES
  PhaseEvent.msg
  PoseEstimate.msg
  PoseEstimateArray.msg
  SceneObject.msg
)

add_service_files(DIRECTORY srv FILES
  Capture.srv
  EstimatePose.srv
  Identify.srv
  PlanTrajectory.srv
  SetPlanningScene.srv
  SetSensorNoise.srv
  Step.srv
)

generate_messages(DEPENDENCIES geometry_msgs std_msgs trajectory_msgs)

catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime std_msgs trajectory_msgs)
