cmake_minimum_required(VERSION 3.16)
# C is enabled on purpose: Debian's VTK (pulled in by pcl_io) needs MPI::MPI_C.
project(pcl_astar VERSION 0.1.0 LANGUAGES C CXX)

option(PCL_ASTAR_BUILD_TOOLS "Build the command-line tools" ON)
option(PCL_ASTAR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PCL_ASTAR_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(PCL_ASTAR_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PCL_ASTAR_BUILD_FUZZERS "Build the libFuzzer targets (needs Clang; implies the sanitizers)" OFF)
option(PCL_ASTAR_BUILD_IO "Build pcl_astar_io, the validated PCD/PLY/OBJ loaders (needs pcl_io)" ON)
option(PCL_ASTAR_BUILD_EXAMPLES "Build the programs of examples/ (the tests run them)" ON)
option(PCL_ASTAR_CORE_ONLY "Build only pcl_astar_core (Eigen and Qhull, no PCL) and its tests" OFF)
option(PCL_ASTAR_WITH_CBC "Link COIN-OR CBC (Debian coinor-libcbc-dev, EPL-2.0, dynamically) for the exact guard cover" ON)
option(PCL_ASTAR_BUILD_DOCS "Add a 'doxygen' target for the API documentation (when Doxygen is found)" ON)
if(PCL_ASTAR_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PCL_ASTAR_BUILD_FUZZERS needs Clang (libFuzzer): configure with CXX=clang++ CC=clang")
  endif()
  set(PCL_ASTAR_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
set(PCL_ASTAR_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/models"
    CACHE PATH "Folder with the shared test models (tests skip with a message when absent)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  message(STATUS "No build type given; using Release for this configuration")
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(PCL_ASTAR_SANITIZE)
  # This project's targets only (the directory scope of this project), not a global flag edit.
  # Eigen turns its "malloc is already aligned" assumption off under ASan, which would make our
  # code free Eigen-aligned buffers that Debian's (uninstrumented) PCL allocated assuming it on:
  # keep it on, as in PCL's build (glibc's and ASan's malloc align to 16 on x86-64).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g -DEIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Qhull REQUIRED CONFIG)
if(PCL_ASTAR_CORE_ONLY)
  # The core and its tests, without PCL (as small_gicp builds its core alone).
  set(PCL_ASTAR_BUILD_TOOLS OFF)
  set(PCL_ASTAR_BUILD_BENCHMARKS OFF)
  set(PCL_ASTAR_BUILD_FUZZERS OFF)
  set(PCL_ASTAR_BUILD_IO OFF)
  set(PCL_ASTAR_BUILD_EXAMPLES OFF)
else()
  find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree filters features)
endif()
if(PCL_ASTAR_BUILD_TOOLS OR PCL_ASTAR_BUILD_FUZZERS OR PCL_ASTAR_BUILD_BENCHMARKS OR
   PCL_ASTAR_BUILD_EXAMPLES)
  set(PCL_ASTAR_BUILD_IO ON) # they all load files through it
endif()
if(PCL_ASTAR_BUILD_IO)
  # pcl_io (and with it VTK) is needed only by pcl_astar_io, the tools and the tests.
  find_package(PCL 1.13 REQUIRED COMPONENTS common io)
endif()

include(GNUInstallDirs)
include(GenerateExportHeader)
# Installed tools find the installed library without LD_LIBRARY_PATH: an RPATH relative to the
# executable (bin/../lib), so that the installed tree can move.
file(RELATIVE_PATH PCL_ASTAR_BIN_TO_LIB "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${PCL_ASTAR_BIN_TO_LIB}")

add_subdirectory(pcl_astar)
if(PCL_ASTAR_BUILD_DOCS)
  find_package(Doxygen QUIET)
  if(DOXYGEN_FOUND)
    configure_file(docs/Doxyfile.in ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile @ONLY)
    add_custom_target(doxygen
      COMMAND Doxygen::doxygen ${CMAKE_CURRENT_BINARY_DIR}/Doxyfile
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
      COMMENT "API documentation in ${CMAKE_CURRENT_BINARY_DIR}/doxygen/html (warnings fail)")
  endif()
endif()

if(PCL_ASTAR_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(PCL_ASTAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(PCL_ASTAR_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(PCL_ASTAR_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(PCL_ASTAR_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---- install and package files ----
include(CMakePackageConfigHelpers)
set(PCL_ASTAR_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_astar)
install(DIRECTORY pcl_astar/include/pcl_astar DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(pcl_astar_installed pcl_astar_core)
if(NOT PCL_ASTAR_CORE_ONLY)
  list(APPEND pcl_astar_installed pcl_astar)
endif()
foreach(lib ${pcl_astar_installed})
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pcl_astar/include/pcl_astar/${lib}_export.h
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_astar)
endforeach()
install(TARGETS ${pcl_astar_installed} EXPORT pcl_astarTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT pcl_astarTargets NAMESPACE pcl_astar:: DESTINATION ${PCL_ASTAR_CMAKE_DIR})
if(PCL_ASTAR_BUILD_IO)
  # A component of its own: find_package(pcl_astar COMPONENTS io) pulls in pcl_io (and VTK).
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pcl_astar/include/pcl_astar/pcl_astar_io_export.h
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_astar)
  install(TARGETS pcl_astar_io EXPORT pcl_astar_ioTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT pcl_astar_ioTargets NAMESPACE pcl_astar:: DESTINATION ${PCL_ASTAR_CMAKE_DIR})
endif()
if(PCL_ASTAR_CORE_ONLY)
  set(PCL_ASTAR_WITH_PCL FALSE)
else()
  set(PCL_ASTAR_WITH_PCL TRUE)
endif()
configure_package_config_file(cmake/pcl_astarConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/pcl_astarConfig.cmake
  INSTALL_DESTINATION ${PCL_ASTAR_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pcl_astarConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pcl_astarConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/pcl_astarConfigVersion.cmake
  DESTINATION ${PCL_ASTAR_CMAKE_DIR})
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/pcl_astar)
