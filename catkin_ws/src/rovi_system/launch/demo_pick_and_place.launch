<?xml version="1.0"?>
<!-- The pick-and-place demo on ROS: the pipeline node with its in-process workcell (headless, as fast as it goes),
     robot_state_publisher for TF, and optionally the pybullet GUI, RViz and a rosbag of the run.
     roslaunch rovi_system demo_pick_and_place.launch [gui:=true] [rviz:=true] [record:=true] [trials:=1]
     Without ROS: rosrun rovi_system demo_pick_and_place -->
<launch>
  <arg name="scenario" default="$(find rovi_system)/scenarios/pick_location_1.yaml"/>
  <arg name="trials" default="1"/>
  <arg name="seed" default="0"/>
  <arg name="out" default="$(env PWD)/demo_results"/>
  <arg name="estimator" default="ransac"/>
  <arg name="gt_pose" default="false"/>
  <arg name="gui" default="false"/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="$(arg out)/pick_and_place.bag"/>
  <arg name="video" default="true"/>

  <param name="use_sim_time" value="true"/>
  <include file="$(find ur5_description)/launch/description.launch">
    <arg name="state_publisher" value="true"/>
  </include>

  <node name="pick_and_place" pkg="rovi_system" type="pick_and_place_node" output="screen" required="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="trials" value="$(arg trials)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="out" value="$(arg out)"/>
    <param name="estimator" value="$(arg estimator)"/>
    <param name="gt_pose" value="$(arg gt_pose)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="video" value="$(arg video)"/>
  </node>

  <node if="$(arg record)" name="record" pkg="rosbag" type="record" output="screen"
        args="-O $(arg bag) /clock /joint_states /tf /tf_static /camera/image_raw /camera/camera_info
              /kinect/depth/points /kinect/depth/image_raw /kinect/color/image_raw /kinect/depth/camera_info
              /pick_and_place/phase_events /pick_and_place/pose_estimate /pick_and_place/estimation_cloud
              /pick_and_place/ground_truth"/>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-f world"/>
</launch>
