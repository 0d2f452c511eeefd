# The contacts seen at one instant; wire-compatible with gazebo_msgs/ContactsState (noetic).
Header header                                   # stamp: sim time of the contacts; frame_id: their frame
gazebo_msgs/ContactState[] states            # one entry per pair of geometries in contact
