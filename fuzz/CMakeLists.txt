# libFuzzer targets: configure with Clang and -DPCL_ASTAR_BUILD_FUZZERS=ON (see .ci/fuzz).
add_executable(fuzz_load_decompose fuzz_load_decompose.cpp)
target_link_libraries(fuzz_load_decompose PRIVATE pcl_astar::pcl_astar_io)
target_compile_options(fuzz_load_decompose PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_load_decompose PRIVATE -fsanitize=fuzzer)
