# Physics and grasp-contact parameters of bullet_sim (~physics; SimConfig keys).
#
# Grasp physics (issue item 4), tuned with test/test_grasp.py: the WSG50 closes on the 1.011 kg milk with 10 N per
# jaw, lifts it 0.3 m and swings it at 1 m/s TCP speed (5 m/s^2 tangential, 2 m/s^2 centripetal); the carton must
# move <= 2 mm relative to the TCP. What mattered, measured on that test:
#   - friction: pybullet multiplies the two bodies' coefficients. Pad 1.5 x carton 1.0 = 1.5 (rubber on cardboard)
#     gives a 30 N friction limit for the 10 N + 10 N squeeze against 9.9 N weight plus ~5 N inertial load.
#     With pybullet's default 0.5 x 0.5 the carton drops at once.
#   - friction anchors (frictionAnchor) on the pads and the objects: without them the box-box contact points
#     creep under a steady tangential load and the carton rotated about the jaw axis and fell (43 mm) at mu 1.5;
#     with them the slip during the whole carry stays below 0.1 mm.
#   - spinning friction: not needed (and 0.005 m made the creep worse without anchors): the 53 x 19 mm pad face
#     gives four contact points whose lateral friction resists torques about the jaw axis.
#   - contact stiffness/damping: a soft contact (3e4 N/m, 300 N s/m) behaved like the default rigid contact with
#     ERP correction; the rigid default is kept, so the pads do not visibly sink into objects.
#   - the jaw centring coupling of the effort controller (controllers.yaml): at 2000 N/m the jaw pair shifted
#     1.5 mm under the sideways inertial load; 20000 N/m keeps it at 0.2 mm.
time_step_s: 0.001
solver_iterations: 150
# Contact breaking threshold: pybullet's 0.02 m is also the radius within which a new contact point is taken for
# an existing one of the manifold (btPersistentManifold::getCacheEntry). With friction anchors an existing point is
# kept, normal and all, while its friction impulse lies inside the Coulomb cone (replaceContactPoint), which a point
# carrying no load always does (0 > 0 is false); it goes only when it drifts beyond the threshold. Measured in the
# pick-and-place at 0.02 m: zero-load points 0.15-0.3 mm apart (some with vertical normals, made where a pad edge
# met the carton) stayed on the pads through the carry, one pad held the carton by a single loaded point and it
# turned 15-48 deg about the jaw axis (it fell at the release); at the release a stale vertical-normal point took
# 7.5 N (dragged the carton 14 mm with the opening jaw), or stale points with tilted normals held 110-780 N
# whatever the drive did (jaws jammed at 71 mm, -35 N to +3 N). Campaigns (seed 0): at
# 0.02 m 87/90 fixed locations, 90/100 random poses; at 0.002 m (with the anchors off while the gripper is open,
# rovi_system SimWorkcellConfig.release_anchors_off) 90/90 and 99/100 (the one failure a planning one).
# test_grasp slip at 0.002 m: 0.26 mm (0.005 m: 0.21 mm).
contact_breaking_threshold_m: 0.002
# With merge_fixed_links (the default) each finger, its slider and its pad are one simulated link, so the whole jaw
# has the pad's material; only the pads touch a grasped object.
robot_links:
  wsg50_tip_l: {lateral_friction: 1.5, friction_anchor: true}
  wsg50_tip_r: {lateral_friction: 1.5, friction_anchor: true}
model_contacts:
  milk: {lateral_friction: 1.0, friction_anchor: true}
  bottle: {lateral_friction: 1.0, friction_anchor: true}
  mug: {lateral_friction: 1.0, friction_anchor: true}
  coffecan: {lateral_friction: 1.0, friction_anchor: true}
  table: {lateral_friction: 1.0}
