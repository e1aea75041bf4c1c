add_library(pcl_astar SHARED
  src/visibility.cpp
  src/kernel.cpp
  src/decomposition.cpp
  src/epsilon_estimation.cpp
  src/star_decomposition.cpp
  src/epsilon_visibility.cpp
  src/normal_orientation.cpp
  src/outward_normal_estimation.cpp)
add_library(pcl_astar::pcl_astar ALIAS pcl_astar)

generate_export_header(pcl_astar
  BASE_NAME PCL_ASTAR
  EXPORT_MACRO_NAME PCL_ASTAR_EXPORTS
  EXPORT_FILE_NAME ${CMAKE_CURRENT_BINARY_DIR}/include/pcl_astar/pcl_astar_export.h)

set_target_properties(pcl_astar PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

target_include_directories(pcl_astar PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(pcl_astar SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_link_libraries(pcl_astar PUBLIC pcl_common pcl_search pcl_kdtree pcl_filters pcl_features Eigen3::Eigen)
# Qhull (PCL's own dependency, Debian libqhull-dev) computes the kernels; private to the library.
target_link_libraries(pcl_astar PRIVATE Qhull::qhull_r)
# OpenMP runs the independent candidate queries of an expansion round, and the per-point
# epsilon estimate, in parallel.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(pcl_astar PRIVATE OpenMP::OpenMP_CXX)
endif()
target_compile_features(pcl_astar PUBLIC cxx_std_17)
# -ffp-contract=off: the flat scan and the box tree must round identically (no FMA fusion).
target_compile_options(pcl_astar PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -ffp-contract=off>)
