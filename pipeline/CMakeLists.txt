# talus_pipeline: configuration, scene building, runs and the `talus` command
# line. The only stage that uses all the others. CLI11 is included only by
# cli.cpp (it is slow to compile). nlohmann::json reads run summaries for
# `talus report`.
file(GLOB TALUS_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TALUS_PIPELINE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(talus_pipeline STATIC ${TALUS_PIPELINE_SOURCES})
target_include_directories(talus_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(talus_pipeline PUBLIC TALUS_VERSION="${PROJECT_VERSION}")
target_link_libraries(talus_pipeline
  PUBLIC talus_dem talus_ingest talus_mesh talus_coupling talus_bench
         tomlplusplus::tomlplusplus fmt::fmt spdlog::spdlog
  PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json hdf5::hdf5_cpp hdf5::hdf5_hl hdf5::hdf5)

add_executable(talus main.cpp)
target_link_libraries(talus PRIVATE talus_pipeline)
