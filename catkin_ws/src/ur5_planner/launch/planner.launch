<launch>
  <!-- ur5_planner's planner node: ~set_planning_scene (rovi_msgs/SetPlanningScene), ~plan (rovi_msgs/PlanTrajectory).
       roslaunch ur5_planner planner.launch [config:=...] [joint_names:="[...]"] -->
  <arg name="name" default="planner" doc="node name: the services are /NAME/plan and /NAME/set_planning_scene"/>
  <arg name="config" default="$(find ur5_planner)/config/planner.yaml"
       doc="YAML with the sections planner (PlannerConfig) and scene (SceneConfig), missing keys the dataclass
            defaults; for the pipeline its own config (rovi_system/config/pick_and_place.yaml), so that the node
            plans with exactly the pipeline's PlannerConfig (the node ignores the other sections)"/>
  <arg name="joint_names" default="" doc="the arm's joint names as a YAML list; empty: ur5_description's"/>
  <node pkg="ur5_planner" type="planner_node" name="$(arg name)" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam param="joint_names" subst_value="true" if="$(eval arg('joint_names') != '')">$(arg joint_names)</rosparam>
  </node>
</launch>
