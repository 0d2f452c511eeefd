<?xml version="1.0"?>
<package format="2">
  <name>ur5_planner</name>
  <version>0.1.0</version>
  <description>Collision-aware motion planning for the UR5 + WSG50: a planning scene on Bullet's GJK built from the URDF
    collision primitives and the workcell models, OMPL planners by name with roadmap reuse, TCP pose goals sampled
    through the analytic IK, time-optimal trajectories (TOPP-RA) and the report's reachability analysis.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>ur5_dynamics</depend>
  <depend>ompl</depend>
  <depend>bullet</depend>
  <depend>eigen</depend>
  <build_depend>pybind11-dev</build_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rovi_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>rovi_models</exec_depend>
  <exec_depend>ur5_description</exec_depend>
  <exec_depend>wsg50</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
