find_package(GTest REQUIRED)
include(GoogleTest)

# pcl_astar_add_test(name library sources...)
function(pcl_astar_add_test name library)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${library} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    PCL_ASTAR_SHARED_DATA_DIR="${PCL_ASTAR_SHARED_DATA_DIR}"
    PCL_ASTAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# pcl_astar_add_tests(library names...): a test test_<name> of test_<name>.cpp for each name.
function(pcl_astar_add_tests library)
  foreach(name ${ARGN})
    pcl_astar_add_test(test_${name} ${library} test_${name}.cpp)
  endforeach()
endfunction()

# The core's tests need only pcl_astar_core (they build with -DPCL_ASTAR_CORE_ONLY=ON).
pcl_astar_add_tests(pcl_astar::pcl_astar_core
  visibility_core visibility_2d decomposition_core winding_number disc_visibility guard_cover
  neighbours)
if(PCL_ASTAR_CORE_ONLY)
  return()
endif()
# The same core and tests build without PCL at all (not in sanitizer builds: time).
if(NOT PCL_ASTAR_SANITIZE)
  add_test(NAME CoreBuildsWithoutPcl COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/core_only/run.sh
    ${PROJECT_SOURCE_DIR})
  set_tests_properties(CoreBuildsWithoutPcl PROPERTIES TIMEOUT 900)
endif()

pcl_astar_add_tests(pcl_astar::pcl_astar
  star_decomposition normal_orientation pipeline prepare_input normal_signs noisy_scans)
pcl_astar_add_tests(pcl_astar::pcl_astar_io point_order visibility_filter io shared_models outliers)

if(PCL_ASTAR_BUILD_TOOLS)
  pcl_astar_add_test(test_tools pcl_astar::pcl_astar_io test_tools.cpp)
  target_compile_definitions(test_tools PRIVATE
    PCL_ASTAR_VISIBLE_TOOL="$<TARGET_FILE:pcl_astar_visible>"
    PCL_ASTAR_DECOMP_TOOL="$<TARGET_FILE:pcl_astar_decomp>"
    PCL_ASTAR_RENDER_TOOL="$<TARGET_FILE:pcl_astar_render>")
  target_link_libraries(test_tools PRIVATE PNG::PNG)
  add_dependencies(test_tools pcl_astar_visible pcl_astar_decomp pcl_astar_render)
  foreach(t test_bad_inputs test_bad_scans_and_formats test_tool_contract test_json_fields
            test_render_and_visible test_outlier_policy)
    pcl_astar_add_test(${t} pcl_astar::pcl_astar_io ${t}.cpp)
    target_compile_definitions(${t} PRIVATE
      PCL_ASTAR_DECOMP_TOOL="$<TARGET_FILE:pcl_astar_decomp>"
      PCL_ASTAR_VISIBLE_TOOL="$<TARGET_FILE:pcl_astar_visible>"
      PCL_ASTAR_RENDER_TOOL="$<TARGET_FILE:pcl_astar_render>")
    add_dependencies(${t} pcl_astar_decomp pcl_astar_visible pcl_astar_render)
  endforeach()
endif()

# The examples, run on the bundled sample (box_set.pcd: three boxes with outward normals).
if(PCL_ASTAR_BUILD_EXAMPLES)
  set(sample ${PROJECT_SOURCE_DIR}/data/box_set.pcd)
  add_test(NAME Example.decompose_pcd COMMAND decompose_pcd ${sample})
  set_tests_properties(Example.decompose_pcd PROPERTIES PASS_REGULAR_EXPRESSION "component 1: ")
  add_test(NAME Example.large_cloud_pipeline COMMAND large_cloud_pipeline ${sample} 2000)
  # Every one of the 5940 points gets a component.
  set_tests_properties(Example.large_cloud_pipeline PROPERTIES
    PASS_REGULAR_EXPRESSION "5940 points, subsample 2000, [0-9]+ components, [0-9]+ guards added by the labelling, 5940 points labelled")
  add_test(NAME Example.visibility_filter COMMAND visibility_filter ${sample} 0 0 0)
  set_tests_properties(Example.visibility_filter PROPERTIES
    PASS_REGULAR_EXPRESSION "[1-9][0-9]* of 5940 points are epsilon-visible")
endif()

# The API documentation builds without a warning (WARN_AS_ERROR), when Doxygen is installed.
if(TARGET doxygen)
  add_test(NAME ApiDocsBuildWithoutWarnings
    COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target doxygen)
endif()

# Regenerates the bundled sample input (not run by the tests).
add_executable(pcl_astar_generate_sample EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/data/generate_box_set.cpp)
target_include_directories(pcl_astar_generate_sample PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pcl_astar_generate_sample PRIVATE pcl_common pcl_io)

# Install into a temporary prefix and build a downstream project against it (not in sanitizer
# builds: an uninstrumented consumer cannot load the instrumented library).
if(NOT PCL_ASTAR_SANITIZE)
  add_test(NAME InstallAndConsume
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/consumer
    ${PROJECT_SOURCE_DIR})
  set_tests_properties(InstallAndConsume PROPERTIES TIMEOUT 600)
endif()

# package.xml: well-formed (xmllint) and a valid format 3 manifest (catkin_pkg), where installed.
find_program(XMLLINT xmllint)
if(XMLLINT)
  add_test(NAME PackageXmlWellFormed COMMAND ${XMLLINT} --noout ${PROJECT_SOURCE_DIR}/package.xml)
endif()
add_test(NAME PackageXmlIsValidFormat3
  COMMAND bash -c "if ! /usr/bin/python3 -c 'import catkin_pkg' 2>/dev/null; then echo 'python3-catkin-pkg not installed: skipped'; exit 77; fi; /usr/bin/python3 -c \"from catkin_pkg.package import parse_package; p = parse_package('${PROJECT_SOURCE_DIR}'); assert p.package_format == 3, p.package_format; p.validate(); print(p.name, p.version, 'format', p.package_format, 'licenses', p.licenses)\"")
set_tests_properties(PackageXmlIsValidFormat3 PROPERTIES SKIP_RETURN_CODE 77)
