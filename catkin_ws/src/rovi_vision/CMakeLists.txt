cmake_minimum_required(VERSION 3.10)
project(rovi_vision)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search filters features sample_consensus segmentation registration)
find_package(OpenMP REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

catkin_python_setup()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  DEPENDS EIGEN3 PCL
)

# The depth core. PCL headers are slow to compile: only the files under src/core/depth that need PCL
# include them (through pcl_internal.hpp); the public headers and the bindings do not.
add_library(${PROJECT_NAME}_core
  src/core/depth/config_params.cpp
  src/core/depth/features.cpp
  src/core/depth/hypotheses.cpp
  src/core/depth/icp.cpp
  src/core/depth/kabsch.cpp
  src/core/depth/params.cpp
  src/core/depth/preprocess.cpp
  src/core/depth/ransac.cpp
  src/core/depth/registration.cpp
  src/core/depth/visibility.cpp
)
target_include_directories(${PROJECT_NAME}_core PUBLIC include)
target_include_directories(${PROJECT_NAME}_core SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_compile_definitions(${PROJECT_NAME}_core PRIVATE ${PCL_DEFINITIONS})
target_compile_options(${PROJECT_NAME}_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(${PROJECT_NAME}_core PRIVATE ${PCL_LIBRARIES} PUBLIC OpenMP::OpenMP_CXX)

pybind11_add_module(_core src/bindings/${PROJECT_NAME}_py.cpp src/bindings/params_py.cpp)
target_include_directories(_core SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIRS})
#catkin_lint: ignore_once undefined_target
target_link_libraries(_core PRIVATE ${PROJECT_NAME}_core)
#catkin_lint: ignore_once undefined_target
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
#catkin_lint: ignore_once undefined_target
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
catkin_install_python(PROGRAMS scripts/benchmark_depth_pose scripts/generate_templates scripts/pose_estimation_node
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Unit tests are pytest files in test/ (run by the workspace's scripts/test); the node's rostest:
  find_package(rostest REQUIRED)
  add_rostest(test/pose_estimation.test)
endif()
