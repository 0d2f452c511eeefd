cmake_minimum_required(VERSION 3.10)
project(rovi_planner)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(Eigen3 REQUIRED)

catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  DEPENDS EIGEN3 orocos_kdl
)

# C++ core: KDL trajectories, no ROS and no Python. Its header needs only Eigen (KDL is forward-declared).
add_library(${PROJECT_NAME}_core src/core/cartesian_trajectory.cpp src/core/joint_selection.cpp)
target_include_directories(${PROJECT_NAME}_core PUBLIC include)
target_compile_features(${PROJECT_NAME}_core PUBLIC cxx_std_17)  # PUBLIC: what links the core (_core) is C++17 too
target_include_directories(${PROJECT_NAME}_core SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME}_core PUBLIC Eigen3::Eigen PRIVATE ${orocos_kdl_LIBRARIES})
target_compile_options(${PROJECT_NAME}_core PRIVATE -Wall -Wextra)

# Private extension module rovi_planner._core (pybind11::module + pybind11_extension = pybind11_add_module).
find_package(pybind11 CONFIG REQUIRED)
add_library(_core MODULE src/bindings/rovi_planner_py.cpp)
target_link_libraries(_core PRIVATE ${PROJECT_NAME}_core pybind11::module)
pybind11_extension(_core)
set_target_properties(_core PROPERTIES CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
