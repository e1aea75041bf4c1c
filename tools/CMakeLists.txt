# Thin command-line tools over the libraries: pcl_astar (the method) and pcl_astar_io (loading).
find_package(PNG REQUIRED) # pictures (Debian libpng-dev, already a dependency of PCL's VTK)

add_executable(pcl_astar_visible pcl_astar_visible.cpp)
target_link_libraries(pcl_astar_visible PRIVATE pcl_astar::pcl_astar_io)
install(TARGETS pcl_astar_visible RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pcl_astar_decomp pcl_astar_decomp.cpp decomp_options.cpp decomp_outputs.cpp)
target_link_libraries(pcl_astar_decomp PRIVATE pcl_astar::pcl_astar_io PNG::PNG)
install(TARGETS pcl_astar_decomp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pcl_astar_render pcl_astar_render.cpp)
target_link_libraries(pcl_astar_render PRIVATE pcl_astar::pcl_astar_io PNG::PNG)
install(TARGETS pcl_astar_render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
