<?xml version="1.0"?>
<!-- Load the WSG50 parameters: ee_T_tcp (global, as in the original system) and the controller namespaces. -->
<launch>
  <rosparam command="load" file="$(find wsg50)/config/wsg50.yaml"/>
</launch>
