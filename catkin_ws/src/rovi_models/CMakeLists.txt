cmake_minimum_required(VERSION 3.10)
project(rovi_models)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS scripts/generate_models
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
