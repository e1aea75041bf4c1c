find_package(benchmark REQUIRED)
add_executable(bench_visibility bench_visibility.cpp)
target_include_directories(bench_visibility PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_link_libraries(bench_visibility PRIVATE pcl_astar::pcl_astar benchmark::benchmark)
