cmake_minimum_required(VERSION 3.10)
project(ur5_planner)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# ur5_dynamics: the analytic IK that samples TCP pose goals (C++ library ur5_dynamics_core).
find_package(catkin REQUIRED COMPONENTS ur5_dynamics)
find_package(ompl REQUIRED)
find_package(Bullet REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(Threads REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS ur5_dynamics
  DEPENDS EIGEN3
)

# C++ core: collision scene and OMPL planning, no ROS and no Python. The public headers need only Eigen.
add_library(${PROJECT_NAME}_core
  src/core/collision_scene.cpp
  src/core/collision_scene_paths.cpp
  src/core/collision_scene_queries.cpp
  src/core/kinematic_model.cpp
  src/core/motion_planner.cpp
  src/core/motion_planner_goals.cpp
  src/core/plan_status.cpp
  src/core/planner_registry.cpp
)
target_include_directories(${PROJECT_NAME}_core PUBLIC include)
target_include_directories(${PROJECT_NAME}_core SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${BULLET_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME}_core PUBLIC Eigen3::Eigen
  PRIVATE ${OMPL_LIBRARIES} ${BULLET_COLLISION_LIBRARY} ${BULLET_MATH_LIBRARY} Threads::Threads)
target_compile_options(${PROJECT_NAME}_core PRIVATE -Wall -Wextra)
set_target_properties(${PROJECT_NAME}_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Private extension module ur5_planner._core (pybind11::module + pybind11_extension = pybind11_add_module).
add_library(_core MODULE src/bindings/ur5_planner_py.cpp)
target_include_directories(_core SYSTEM PRIVATE ${catkin_INCLUDE_DIRS} ${OMPL_INCLUDE_DIRS})
target_link_libraries(_core PRIVATE ${PROJECT_NAME}_core ${catkin_LIBRARIES} ${OMPL_LIBRARIES} pybind11::module)
target_compile_definitions(_core PRIVATE UR5_PLANNER_WITH_UR5_DYNAMICS)
pybind11_extension(_core)
set_target_properties(_core PROPERTIES CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

catkin_install_python(PROGRAMS scripts/benchmark_collision scripts/planner_node
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
