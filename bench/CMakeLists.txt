find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_visibility bench_visibility.cpp)
  target_include_directories(bench_visibility PRIVATE ${PROJECT_SOURCE_DIR}/test)
  target_link_libraries(bench_visibility PRIVATE pcl_astar::pcl_astar benchmark::benchmark)
else()
  message(STATUS "Google Benchmark not found (Debian libbenchmark-dev): bench_visibility skipped")
endif()

add_executable(bench_models bench_models.cpp)

target_link_libraries(bench_models PRIVATE pcl_astar::pcl_astar_io)
target_compile_definitions(bench_models PRIVATE PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}")
add_executable(bench_disc_queries bench_disc_queries.cpp)
target_link_libraries(bench_disc_queries PRIVATE pcl_astar::pcl_astar_io)
target_compile_definitions(bench_disc_queries PRIVATE PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}")
add_executable(bench_refinement bench_refinement.cpp)
target_link_libraries(bench_refinement PRIVATE pcl_astar::pcl_astar_io)
target_compile_definitions(bench_refinement PRIVATE PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}")

# Exact visibility on the meshes through VTK (PCL's own dependency, found with pcl_io).
find_package(VTK QUIET COMPONENTS FiltersGeneral CommonDataModel)
if(VTK_FOUND)
  add_executable(bench_exact_visibility bench_exact_visibility.cpp)
  
  target_link_libraries(bench_exact_visibility PRIVATE pcl_astar::pcl_astar_io
    VTK::FiltersGeneral VTK::CommonDataModel)
  find_package(OpenMP REQUIRED)
  target_link_libraries(bench_exact_visibility PRIVATE OpenMP::OpenMP_CXX)
  # The point-cloud winding number against the mesh's exact inside test.
  add_executable(bench_winding_number bench_winding_number.cpp)
  target_link_libraries(bench_winding_number PRIVATE pcl_astar::pcl_astar_io
    VTK::FiltersGeneral VTK::CommonDataModel)
  target_compile_definitions(bench_winding_number PRIVATE
    PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}")
  target_compile_definitions(bench_exact_visibility PRIVATE
    PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}")
  # The decomposition's default path on spoilt samples and a simulated scan, scored on the mesh.
  add_executable(bench_robustness bench_robustness.cpp)
  target_link_libraries(bench_robustness PRIVATE pcl_astar::pcl_astar_io
    VTK::FiltersGeneral VTK::CommonDataModel OpenMP::OpenMP_CXX)
  target_compile_definitions(bench_robustness PRIVATE
    PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}")
else()
  message(STATUS "VTK not found: bench_exact_visibility skipped")
endif()

# Uniform samples on a mesh (scaling runs, normal-orientation comparison).
add_executable(pcl_astar_sample_mesh sample_mesh.cpp)

target_link_libraries(pcl_astar_sample_mesh PRIVATE pcl_astar::pcl_astar_io)

add_executable(bench_normals bench_normals.cpp)
target_include_directories(bench_normals PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_link_libraries(bench_normals PRIVATE pcl_astar::pcl_astar_io)
target_compile_definitions(bench_normals PRIVATE PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}")
