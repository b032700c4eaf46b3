# talus_pipeline: configuration, scene building, runs and the `talus` command
# line. The only stage that uses all the others. CLI11 is included only by
# cli.cpp (it is slow to compile). nlohmann::json reads run summaries for
# `talus report`.
file(GLOB TALUS_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TALUS_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(talus_pipeline STATIC ${TALUS_PIPELINE_SOURCES})
target_include_directories(talus_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(talus_pipeline PUBLIC TALUS_VERSION="${PROJECT_VERSION}")

# The engine fingerprint in the stage cache's keys (scripts/engine-fingerprint.cmake):
# a hash of dem/ and mesh/ and of the settings that change what they compute,
# regenerated when one of those files changes. The header is rewritten only
# when the hash changes; the stamp tells the build the step is done.
file(GLOB TALUS_FINGERPRINTED_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/dem/*.cpp ${PROJECT_SOURCE_DIR}/dem/*.hpp
     ${PROJECT_SOURCE_DIR}/mesh/*.cpp ${PROJECT_SOURCE_DIR}/mesh/*.hpp)
string(REPLACE ";" "|" fingerprinted_sources "${TALUS_FINGERPRINTED_SOURCES}")
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type)
set(fingerprint_settings "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} | ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type}}"
    " | arch ${TALUS_ARCH_FLAGS} | sanitize ${TALUS_SANITIZE} | fuzz ${TALUS_FUZZ} | CGAL ${CGAL_VERSION} | Eigen ${Eigen3_VERSION}")
string(REPLACE ";" "" fingerprint_settings "${fingerprint_settings}")
set(fingerprint_header ${CMAKE_CURRENT_BINARY_DIR}/generated/pipeline/engine_fingerprint.hpp)
set(fingerprint_stamp ${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint.stamp)
add_custom_command(
  OUTPUT ${fingerprint_stamp}
  BYPRODUCTS ${fingerprint_header}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${fingerprint_header} -DSOURCES=${fingerprinted_sources}
          -DBUILD_SETTINGS=${fingerprint_settings} -P ${PROJECT_SOURCE_DIR}/scripts/engine-fingerprint.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${fingerprint_stamp}
  DEPENDS ${TALUS_FINGERPRINTED_SOURCES} ${PROJECT_SOURCE_DIR}/scripts/engine-fingerprint.cmake
  COMMENT "Fingerprinting the engine and mesher for the stage cache"
  VERBATIM)
target_sources(talus_pipeline PRIVATE ${fingerprint_stamp})
# The one file that reads the generated header: compiled on its own (outside the batched
# build's unity files), so a change to the engine recompiles it alone.
set_source_files_properties(build_identity.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(talus_pipeline PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(talus_pipeline
  PUBLIC talus_dem talus_ingest talus_mesh talus_coupling talus_bench
         tomlplusplus::tomlplusplus fmt::fmt spdlog::spdlog
  PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json hdf5::hdf5 hdf5::hdf5_cpp hdf5::hdf5_hl)

add_executable(talus main.cpp)
target_link_libraries(talus PRIVATE talus_pipeline)
