<?xml version="1.0"?>
<package format="2">
  <name>rovi_vision</name>
  <version>0.1.0</version>
  <description>Object pose estimation for the ROVI workcell: depth-based (voxel, normals, FPFH or spin images,
    seeded RANSAC on similar triangles, ICP) on PCL behind pybind11, with a Python API.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>eigen</build_depend>
  <build_depend>libpcl-all-dev</build_depend>
  <build_depend>pybind11-dev</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <build_export_depend>libpcl-all-dev</build_export_depend>
  <exec_depend>libpcl-all</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>rovi_models</exec_depend>
  <exec_depend>rovi_msgs</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>rostest</test_depend>
</package>
