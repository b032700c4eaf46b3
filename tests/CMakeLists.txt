# One Catch2 executable per stage; every test case carries the tag [fast] or
# [slow], which becomes its ctest label (ctest -L fast runs the quick ones).
include(Catch)
set(TALUS_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# TALUS_BATCHED_BUILD: the headers most test files include, parsed once per
# test executable (about half of a test file's compile time is reading them).
set(TALUS_TEST_COMMON_HEADERS <catch2/catch_test_macros.hpp> <catch2/matchers/catch_matchers_floating_point.hpp>
    <catch2/matchers/catch_matchers_string.hpp> <Eigen/Dense> <algorithm> <cmath> <filesystem> <fstream> <random> <sstream>
    <string> <vector> ${PROJECT_SOURCE_DIR}/dem/simulation.hpp)
set(TALUS_TEST_PIPELINE_HEADERS <nlohmann/json.hpp> <fmt/format.h> ${PROJECT_SOURCE_DIR}/pipeline/config.hpp)

# Registers a test executable's cases with ctest, prefixed with the stage: each
# tag [fast] or [slow] becomes a label. One OpenMP thread per test: ctest -j2
# already fills both cores; tests of threading set their thread count
# themselves. Catch2 3.7's discovery has no tags-as-labels option, so each tag
# is discovered with its own label; a test carrying neither tag still runs,
# labelled "untagged".
function(talus_discover_tests target stage)
  foreach(speed fast slow)
    catch_discover_tests(${target} TEST_SPEC "[${speed}]" TEST_PREFIX "${stage}: " TEST_LIST ${target}_${speed}
      DISCOVERY_MODE PRE_TEST PROPERTIES LABELS ${speed} ENVIRONMENT "OMP_NUM_THREADS=1")
  endforeach()
  catch_discover_tests(${target} TEST_SPEC "~[fast]~[slow]" TEST_PREFIX "${stage}: " TEST_LIST ${target}_untagged
    DISCOVERY_MODE PRE_TEST PROPERTIES LABELS untagged ENVIRONMENT "OMP_NUM_THREADS=1")
endfunction()

function(talus_stage_tests stage)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${stage} ${sources})
  target_link_libraries(test_${stage} PRIVATE Catch2::Catch2WithMain ${ARGN})
  target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${stage} PRIVATE
    TALUS_TEST_DATA_DIR="${TALUS_TEST_DATA_DIR}"
    TALUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TALUS_EXECUTABLE="$<TARGET_FILE:talus>")
  if(TALUS_BATCHED_BUILD)
    target_precompile_headers(test_${stage} PRIVATE ${TALUS_TEST_COMMON_HEADERS})
    if(stage STREQUAL "pipeline" OR stage STREQUAL "coupling")
      target_precompile_headers(test_${stage} PRIVATE ${TALUS_TEST_PIPELINE_HEADERS})
    endif()
  endif()
  talus_discover_tests(test_${stage} ${stage})
endfunction()

# The "no allocation in the step" tests of a stage (tests/<stage>/allocations/) count the
# allocations through a replaced global operator new (support/allocation_counter.cpp), so
# they have an executable of their own: test_<stage>_allocations.
function(talus_allocation_tests stage)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/allocations/*.cpp)
  add_executable(test_${stage}_allocations ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/allocation_counter.cpp)
  target_link_libraries(test_${stage}_allocations PRIVATE Catch2::Catch2WithMain ${ARGN})
  target_include_directories(test_${stage}_allocations PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${stage})
  talus_discover_tests(test_${stage}_allocations ${stage})
endfunction()

talus_stage_tests(dem talus_dem)
talus_stage_tests(bench talus_bench)
talus_allocation_tests(dem talus_dem)
talus_stage_tests(ingest talus_ingest talus_mesh GDAL::GDAL)
talus_stage_tests(mesh talus_mesh talus_ingest)
talus_stage_tests(coupling talus_coupling talus_pipeline netCDF::netcdf PkgConfig::NETCDF_CXX4 nlohmann_json::nlohmann_json)
talus_allocation_tests(coupling talus_coupling)
# The report tests decode PNGs (libpng) and write GeoTIFF DTMs with the ingest tests' writer.
find_package(PNG REQUIRED)
talus_stage_tests(pipeline talus_pipeline nlohmann_json::nlohmann_json hdf5::hdf5 hdf5::hdf5_hl GDAL::GDAL PNG::PNG)
if(TARGET test_pipeline)
  target_sources(test_pipeline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ingest/synthetic_inputs.cpp)
endif()
foreach(stage pipeline)
  if(TARGET test_${stage})
    add_dependencies(test_${stage} talus)
  endif()
endforeach()

# The layering rules (dem/ depends on Eigen and OpenMP only, GDAL/CGAL/NetCDF
# inside their stage's .cpp files), checked on the sources.
add_test(NAME "checks: stage dependency rules" COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/checks/stage_dependencies.cmake)
set_tests_properties("checks: stage dependency rules" PROPERTIES LABELS fast)
add_test(NAME "checks: engine fingerprint" COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
         -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/engine_fingerprint_check -P ${CMAKE_CURRENT_SOURCE_DIR}/checks/engine_fingerprint.cmake)
set_tests_properties("checks: engine fingerprint" PROPERTIES LABELS fast)
