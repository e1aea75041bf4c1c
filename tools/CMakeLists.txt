add_executable(pcl_astar_visible pcl_astar_visible.cpp)
target_link_libraries(pcl_astar_visible PRIVATE pcl_astar::pcl_astar pcl_io)
install(TARGETS pcl_astar_visible RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pcl_astar_decomp pcl_astar_decomp.cpp)
target_link_libraries(pcl_astar_decomp PRIVATE pcl_astar::pcl_astar pcl_io)
install(TARGETS pcl_astar_decomp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
