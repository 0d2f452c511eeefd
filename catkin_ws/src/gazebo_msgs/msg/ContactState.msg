# One pair of collision geometries in contact; wire-compatible with gazebo_msgs/ContactState (noetic).
string info                                   # free text
string collision1_name                        # "model::link::collision"
string collision2_name                        # "model::link::collision"
geometry_msgs/Wrench[] wrenches               # per contact point [N, N m]
geometry_msgs/Wrench total_wrench             # the sum of wrenches [N, N m]
geometry_msgs/Vector3[] contact_positions     # [m] in the header's frame
geometry_msgs/Vector3[] contact_normals       # unit vectors in the header's frame
float64[] depths                              # [m] penetration depth per contact point
