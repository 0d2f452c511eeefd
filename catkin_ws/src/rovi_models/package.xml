<?xml version="1.0"?>
<package format="2">
  <name>rovi_models</name>
  <version>0.1.0</version>
  <description>ROVI workcell models: the generator of the table, obstacle, graspable-object and sensor models
    (URDF, OBJ meshes, textures, PCD model clouds, metadata) and the workcell world, plus a Python API that
    resolves model names to files and loads the world file.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>ur5_description</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
