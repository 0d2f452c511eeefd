"""ros_utils: helpers shared by ROVI's nodes and tests.

- ``ros_utils.transforms``: numpy 4x4 <-> geometry_msgs <-> xyz + rpy / quaternion (x, y, z, w).
- ``ros_utils.params``: typed config dataclasses loaded with validation (dicts, YAML, ROS params).
- ``ros_utils.testing``: a private loopback roscore for tests.
- ``ros_utils.packages``: a package's folder in the devel or install space (``package_root``).
- ``ros_utils.sim_client``: the Python client of the bullet_sim node (the original's gazebo.h).
"""
