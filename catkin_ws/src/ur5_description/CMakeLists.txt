cmake_minimum_required(VERSION 3.10)
project(ur5_description)

find_package(catkin REQUIRED)

catkin_python_setup()
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/description.test)
endif()

catkin_install_python(PROGRAMS scripts/generate_urdf DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
