cmake_minimum_required(VERSION 3.10)
project(rovi_planner)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES rovi_planner_core
  DEPENDS orocos_kdl EIGEN3
)

# C++ core: KDL trajectories, no ROS and no Python.
add_library(rovi_planner_core src/core/cartesian_trajectory.cpp)
target_include_directories(rovi_planner_core PUBLIC include)
target_include_directories(rovi_planner_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(rovi_planner_core PUBLIC ${orocos_kdl_LIBRARIES})
target_compile_options(rovi_planner_core PRIVATE -Wall -Wextra)
set_target_properties(rovi_planner_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Private extension module rovi_planner._core.
pybind11_add_module(_core src/bindings/rovi_planner_py.cpp)
target_link_libraries(_core PRIVATE rovi_planner_core)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

install(TARGETS rovi_planner_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
