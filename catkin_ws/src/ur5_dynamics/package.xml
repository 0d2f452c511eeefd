<?xml version="1.0"?>
<package format="2">
  <name>ur5_dynamics</name>
  <version>0.1.0</version>
  <description>UR5 kinematics and dynamics: closed-form analytic forward/inverse kinematics (all 8 solutions) and
    KDL dynamics (mass matrix, Christoffel-consistent Coriolis matrix, gravity, recursive Newton-Euler) with the
    WSG50 gripper as payload; C++ library ur5_dynamics_core and the pybind11 Python module ur5_dynamics.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>pybind11-dev</build_depend>
  <depend>eigen</depend>
  <depend>liborocos-kdl-dev</depend>
  <build_depend>libkdl-parser-dev</build_depend>
  <exec_depend>ur5_description</exec_depend>
  <exec_depend>wsg50</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
