<?xml version="1.0"?>
<package format="2">
  <name>rovi_planner</name>
  <version>0.1.0</version>
  <description>Interpolation-based Cartesian trajectories on KDL (linear segments with trapezoidal profiles, rounded-corner
    paths with one trapezoidal profile), sampled in C++ behind pybind11, and their conversion to UR5 joint trajectories
    through the analytic IK.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>liborocos-kdl-dev</depend>
  <depend>eigen</depend>
  <build_depend>pybind11-dev</build_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>ur5_dynamics</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>genpy</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
