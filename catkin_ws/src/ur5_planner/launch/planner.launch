<launch>
  <!-- ur5_planner's planning service ~plan (rovi_msgs/PlanTrajectory). -->
  <arg name="scene_source" default="world"/>
  <node pkg="ur5_planner" type="planner_node" name="planner" output="screen">
    <rosparam command="load" file="$(find ur5_planner)/config/planner.yaml"/>
    <param name="scene_source" value="$(arg scene_source)"/>
  </node>
</launch>
