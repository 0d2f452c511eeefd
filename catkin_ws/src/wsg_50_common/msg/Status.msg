# The gripper's state (the WSG50 driver's ~status); wire-compatible with wsg_50_common/Status.
string status         # free text
float32 width         # [mm] jaw gap
float32 speed         # [mm/s]
float32 acc           # [mm/s^2]
float32 force         # [N] grasping force
float32 force_finger0 # [N]
float32 force_finger1 # [N]
