# Three libraries, one per layer (docs/architecture.md):
#  - pcl_astar_core: the method on plain arrays (visibility, box tree, kernels, decomposition
#    loop). Needs Eigen, Qhull and (optionally) OpenMP, not PCL: built alone with
#    -DPCL_ASTAR_CORE_ONLY=ON.
#  - pcl_astar: the PCL classes and pipeline pieces (StarDecomposition, VisibilityFilter,
#    OutwardNormalEstimation, StarSubsample, transferNormals, meshToPointNormals).
#  - pcl_astar_io: validated PCD/PLY/OBJ loading (needs pcl_io, and with it VTK).
# SHARED or STATIC follows BUILD_SHARED_LIBS (shared when unset, as PCL is).
if(NOT DEFINED BUILD_SHARED_LIBS)
  set(BUILD_SHARED_LIBS ON)
endif()

find_package(OpenMP)

function(pcl_astar_library name export_macro)
  add_library(${name} ${ARGN})
  add_library(pcl_astar::${name} ALIAS ${name})
  generate_export_header(${name}
    BASE_NAME ${export_macro}
    EXPORT_MACRO_NAME ${export_macro}_EXPORTS
    EXPORT_FILE_NAME ${CMAKE_CURRENT_BINARY_DIR}/include/pcl_astar/${name}_export.h)
  set_target_properties(${name} PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    POSITION_INDEPENDENT_CODE ON
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${name} PUBLIC cxx_std_17)
  # -ffp-contract=off: the flat scan and the box tree must round identically (no FMA fusion).
  target_compile_options(${name} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -ffp-contract=off>)
  # OpenMP runs independent queries (expansion candidates, per-point estimates) in parallel.
  if(OpenMP_CXX_FOUND)
    target_link_libraries(${name} PRIVATE OpenMP::OpenMP_CXX)
  endif()
endfunction()

pcl_astar_library(pcl_astar_core PCL_ASTAR_CORE
  src/point_data.cpp
  src/visibility.cpp
  src/kernel.cpp
  src/decomposition/options.cpp
  src/decomposition/loop.cpp
  src/decomposition/starts.cpp
  src/decomposition/expansion.cpp
  src/decomposition/refinement.cpp
  src/decomposition/coherence.cpp
  src/decomposition/lower_bound.cpp
  src/decomposition/labelling.cpp
  src/winding_number.cpp
  src/neighbours.cpp
  src/grid_neighbours.cpp
  src/guard_cover.cpp
  src/exact_cover.cpp
  src/disc_model.cpp
  src/disc_visibility.cpp
  src/huge_pages.cpp
  src/sort_keys.cpp)
target_link_libraries(pcl_astar_core PUBLIC Eigen3::Eigen)
# Qhull (PCL's own dependency, Debian libqhull-dev) computes the kernels; private to the library.
target_link_libraries(pcl_astar_core PRIVATE Qhull::qhull_r)
# COIN-OR CBC (EPL-2.0, Debian coinor-libcbc-dev) solves the exact guard cover
# (Refinement::Exact); linked dynamically and privately, by full paths from pkg-config so that
# the exported targets need no imported target of it.
if(PCL_ASTAR_WITH_CBC)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(CBC QUIET cbc)
  endif()
  if(NOT CBC_FOUND)
    message(FATAL_ERROR "COIN-OR CBC not found: install coinor-libcbc-dev (Debian), or configure "
                        "with -DPCL_ASTAR_WITH_CBC=OFF (then Refinement::Exact is refused)")
  endif()
  target_compile_definitions(pcl_astar_core PRIVATE PCL_ASTAR_HAVE_CBC)
  target_include_directories(pcl_astar_core SYSTEM PRIVATE ${CBC_INCLUDE_DIRS})
  target_link_libraries(pcl_astar_core PRIVATE ${CBC_LINK_LIBRARIES})
endif()

if(PCL_ASTAR_CORE_ONLY)
  return()
endif()

pcl_astar_library(pcl_astar PCL_ASTAR
  src/epsilon_estimation.cpp
  src/star_decomposition.cpp
  src/visibility_filter.cpp
  src/normal_orientation.cpp
  src/normal_smoothing.cpp
  src/outward_normal_estimation.cpp
  src/subsample.cpp
  src/normal_transfer.cpp
  src/prepare_input.cpp
  src/outliers.cpp
  src/input_outliers.cpp
  src/mesh_points.cpp)
# PCL's imported targets carry their own include directories (as system directories): no
# absolute ${PCL_INCLUDE_DIRS} goes into the exported target.
target_link_libraries(pcl_astar PUBLIC pcl_astar_core pcl_common pcl_search pcl_kdtree pcl_filters
  pcl_features)

if(PCL_ASTAR_BUILD_IO)
  pcl_astar_library(pcl_astar_io PCL_ASTAR_IO
    src/io/cloud_io.cpp
    src/io/header_checks.cpp
    src/io/mesh_io.cpp
    src/io/input.cpp)
  target_link_libraries(pcl_astar_io PUBLIC pcl_astar pcl_io)
endif()
