# One collision object of a planning scene (ur5_planner.PlanningScene), placed in the world frame.
string name                  # instance name, e.g. "milk1"
string model_type            # models/<model_type>/model.urdf gives its collision primitives, e.g. "milk"
geometry_msgs/Pose pose      # world_T_obj [m]; an attached object: its pose at attach_q_rad
bool attached                # it moves with link (rigidly attached at attach_q_rad)
string link                  # attached: the robot link it is attached to, e.g. "tcp"
string[] touch_links         # attached: robot links allowed to touch it (the gripper's)
float64[] attach_q_rad       # attached: the 6 arm joints [rad] at which it was attached
