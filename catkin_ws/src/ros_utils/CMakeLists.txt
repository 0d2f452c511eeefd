cmake_minimum_required(VERSION 3.10)
project(ros_utils C)

find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()

# LD_PRELOAD shim (scripts/env.sh preloads it): roscpp's XML-RPC port binds loopback under a loopback ROS_IP, as
# its TCPROS port already does. See src/loopback_bind.c.
add_library(rovi_loopback_bind SHARED src/loopback_bind.c)
target_link_libraries(rovi_loopback_bind ${CMAKE_DL_LIBS})
install(TARGETS rovi_loopback_bind LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
