<?xml version="1.0"?>
<!-- The pose-estimation service node: ~estimate_pose (rovi_msgs/EstimatePose), ~estimate (rovi_msgs/PoseEstimate),
     ~estimation_cloud (sensor_msgs/PointCloud2, world frame).
       roslaunch rovi_vision pose_estimation.launch [ns:=...] [pipeline_config:=...] [cloud_topic:=...] -->
<launch>
  <arg name="ns" default="/" doc="namespace of the node (its names are relative)"/>
  <arg name="name" default="pose_estimation" doc="node name: the service is NS/NAME/estimate_pose"/>
  <arg name="cloud_topic" default="/kinect/depth/points" doc="the depth sensor's PointCloud2 topic (any frame with tf to world)"/>
  <arg name="image_topic" default="/camera/image_raw" doc="the top camera's image topic (method linemod)"/>
  <arg name="lazy_subscribe" default="true" doc="subscribe to the sensors only while a request waits for a frame"/>
  <arg name="pipeline_config" default=""
       doc="the pipeline's YAML (e.g. rovi_system/config/pick_and_place.yaml), loaded into the node's namespace: its
            'vision' and 'vision_retry' replace ~depth and ~depth_retry, so the node estimates as the pipeline does
            in process (the node reads no other of its keys); empty: config/pose_estimation.yaml only"/>
  <group ns="$(arg ns)">
    <node name="$(arg name)" pkg="rovi_vision" type="pose_estimation_node" output="screen">
      <rosparam command="load" file="$(find rovi_vision)/config/pose_estimation.yaml"/>
      <param name="cloud_topic" value="$(arg cloud_topic)"/>
      <param name="image_topic" value="$(arg image_topic)"/>
      <param name="lazy_subscribe" value="$(arg lazy_subscribe)"/>
      <rosparam if="$(eval pipeline_config != '')" command="load" file="$(arg pipeline_config)"/>
    </node>
  </group>
</launch>
