cmake_minimum_required(VERSION 3.10)
project(ur5_dynamics)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED)
find_package(orocos_kdl REQUIRED)
# kdl_parser by library and header only: its CMake config pulls in urdf -> pluginlib -> ament, broken on Debian
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
find_package(Threads REQUIRED)  # the batch calls' threads

catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  DEPENDS EIGEN3
)

# C++ core: analytic kinematics and KDL dynamics; no ROS and no Python.
add_library(${PROJECT_NAME}_core src/core/rigid_body_chain.cpp src/core/ur5_dynamics.cpp src/core/ur5_kinematics.cpp)
target_include_directories(${PROJECT_NAME}_core PUBLIC include)
target_compile_features(${PROJECT_NAME}_core PUBLIC cxx_std_17)  # PUBLIC: what links the core (_core) is C++17 too
target_include_directories(${PROJECT_NAME}_core SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${KDL_PARSER_INCLUDE_DIR})
target_link_libraries(${PROJECT_NAME}_core PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE ${orocos_kdl_LIBRARIES} ${KDL_PARSER_LIBRARY})
target_compile_options(${PROJECT_NAME}_core PRIVATE -Wall -Wextra)
set_target_properties(${PROJECT_NAME}_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Private extension module ur5_dynamics._core.
# (pybind11::module + pybind11_extension = pybind11_add_module, spelled out so that catkin_lint sees the target)
add_library(_core MODULE src/bindings/fast_dynamics.cpp src/bindings/ur5_dynamics_py.cpp)
target_link_libraries(_core PRIVATE ${PROJECT_NAME}_core pybind11::module)
pybind11_extension(_core)
set_target_properties(_core PROPERTIES CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

catkin_install_python(PROGRAMS scripts/benchmark DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
