find_package(benchmark REQUIRED)
add_executable(bench_visibility bench_visibility.cpp)
target_include_directories(bench_visibility PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_link_libraries(bench_visibility PRIVATE pcl_astar::pcl_astar benchmark::benchmark)

add_executable(bench_models bench_models.cpp)
target_include_directories(bench_models PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(bench_models PRIVATE pcl_astar::pcl_astar pcl_io)
target_compile_definitions(bench_models PRIVATE PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}")
