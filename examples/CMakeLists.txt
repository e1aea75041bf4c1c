# Short programs that use pcl_astar as a downstream project would. Built in the project's tree
# (the tests run them on data/box_set.pcd) and, by test/consumer/run.sh, as a project of its
# own against the installed package:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix>
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.16)
  project(pcl_astar_examples LANGUAGES C CXX) # C: pcl_io's VTK needs MPI::MPI_C
  find_package(pcl_astar REQUIRED COMPONENTS io)
endif()
foreach(example decompose_pcd large_cloud_pipeline visibility_filter)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE pcl_astar::pcl_astar pcl_io)
endforeach()
