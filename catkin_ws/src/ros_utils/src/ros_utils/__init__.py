"""ros_utils."""
