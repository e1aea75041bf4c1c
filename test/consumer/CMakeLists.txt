# A downstream project: finds the installed pcl_astar and links pcl_astar::pcl_astar.
cmake_minimum_required(VERSION 3.16)
project(pcl_astar_consumer LANGUAGES C CXX)
find_package(pcl_astar REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pcl_astar::pcl_astar)
