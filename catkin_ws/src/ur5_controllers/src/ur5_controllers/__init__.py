"""ur5_controllers."""
