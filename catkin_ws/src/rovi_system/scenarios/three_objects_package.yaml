# Issue 16's acceptance scene: the milk, the bottle and the package (a new model, no grasp table: its grasps come
# from its shape), with the three standard obstacles; the trial picks the bottle and the other two must stay where
# they stand (each <= 2 mm). 0.25 m between the centres: a jaw's slide-in passes beside each.
name: three_objects_package
objects:
  - {name: milk1, model: milk, pick: {x: 0.15, y: 1.05, yaw: 0.0}}
  - {name: bottle1, model: bottle, pick: {x: 0.40, y: 1.05, yaw: 0.0}}
  - {name: package1, model: package, pick: {x: 0.65, y: 1.05, yaw: 0.3}}
target: bottle1
place: {x: 0.70, y: 0.10}
obstacles: standard
noise: {kinect_depth_sigma_m: 0.0, camera_intensity_sigma: 0.0}
seed: 16
