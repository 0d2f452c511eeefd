cmake_minimum_required(VERSION 3.10)
project(ur5_controllers)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/trajectory_action.test)
  add_rostest(test/controller_surface.test)
endif()
