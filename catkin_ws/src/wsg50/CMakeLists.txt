cmake_minimum_required(VERSION 3.10)
project(wsg50)

find_package(catkin REQUIRED)

catkin_python_setup()
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/gripper_action.test)
endif()

install(DIRECTORY config launch urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
