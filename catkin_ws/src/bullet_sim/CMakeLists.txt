cmake_minimum_required(VERSION 3.10)
project(bullet_sim)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

catkin_install_python(PROGRAMS scripts/${PROJECT_NAME}_node scripts/benchmark
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/workcell.test)
  add_rostest(test/sensor_topics.test)
  add_rostest(test/gazebo_surface.test)
  add_rostest(test/gazebo_namespace.test)
endif()
