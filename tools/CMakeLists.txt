add_executable(pcl_astar_visible pcl_astar_visible.cpp)
target_link_libraries(pcl_astar_visible PRIVATE pcl_astar::pcl_astar pcl_io)
install(TARGETS pcl_astar_visible RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pcl_astar_decomp pcl_astar_decomp.cpp)
target_link_libraries(pcl_astar_decomp PRIVATE pcl_astar::pcl_astar pcl_io)
# OpenMP carries normals from a subsample to every point of a large cloud in parallel.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(pcl_astar_decomp PRIVATE OpenMP::OpenMP_CXX)
endif()
install(TARGETS pcl_astar_decomp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Pictures: libpng (Debian libpng-dev, already a dependency of PCL's VTK) writes them.
find_package(PNG REQUIRED)
target_link_libraries(pcl_astar_decomp PRIVATE PNG::PNG)
add_executable(pcl_astar_render pcl_astar_render.cpp)
target_link_libraries(pcl_astar_render PRIVATE pcl_astar::pcl_astar pcl_io PNG::PNG)
install(TARGETS pcl_astar_render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
