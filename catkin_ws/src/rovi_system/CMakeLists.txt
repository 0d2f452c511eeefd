cmake_minimum_required(VERSION 3.10)
project(rovi_system)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

# Executables: experiments, demos and nodes. Every one answers --help.
set(ROVI_SYSTEM_SCRIPTS
  scripts/benchmarks
  scripts/compare_backends
  scripts/demo_kinematics
  scripts/demo_pick_and_place
  scripts/identification
  scripts/pick_and_place
  scripts/pick_and_place_node
  scripts/pick_area
  scripts/planning_interpolation
  scripts/planning_sampling
  scripts/pose_estimation
  scripts/ray_benchmark
  scripts/reachability
  scripts/record_cost
  scripts/replay
  scripts/report
  scripts/reproduce
  scripts/soak
  scripts/workcell_markers_node
)
catkin_install_python(PROGRAMS ${ROVI_SYSTEM_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch scenarios DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/pick_and_place.test)
  add_rostest(test/workcell_contract.test)
  add_rostest(test/real_cell.test)
  add_rostest(test/workcell_markers.test)
  add_rostest(test/trial_recording.test)
endif()
