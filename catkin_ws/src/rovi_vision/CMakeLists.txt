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
  LIBRARIES rovi_vision_core
  DEPENDS EIGEN3 PCL
)

# The depth core. PCL headers are slow to compile: only the three files under src/core/depth that
# need PCL include it (through pcl_internal.hpp); the public headers and the bindings do not.
add_library(rovi_vision_core
  src/core/depth/kabsch.cpp
  src/core/depth/params.cpp
  src/core/depth/preprocess.cpp
  src/core/depth/features.cpp
  src/core/depth/registration.cpp
)
target_include_directories(rovi_vision_core PUBLIC include ${EIGEN3_INCLUDE_DIRS})
target_include_directories(rovi_vision_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(rovi_vision_core PRIVATE ${PCL_DEFINITIONS})
target_compile_options(rovi_vision_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(rovi_vision_core PRIVATE ${PCL_LIBRARIES} PUBLIC OpenMP::OpenMP_CXX)

pybind11_add_module(_core src/bindings/rovi_vision_py.cpp)
target_link_libraries(_core PRIVATE rovi_vision_core)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

install(TARGETS rovi_vision_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
