# libFuzzer harnesses (clang only; configure with -DTALUS_FUZZ=ON, which also
# instruments the libraries with -fsanitize=fuzzer-no-link). Run by
# scripts/sanitize-and-fuzz.sh over the corpora in fuzz/corpus/<harness>/: in
# CI for a fixed number of inputs from a fixed seed (deterministic), by time
# for exploration; findings become regression tests and corpus entries.
foreach(harness scene_config raster_probe mesh_read)
  add_executable(fuzz_${harness} fuzz_${harness}.cpp)
  target_include_directories(fuzz_${harness} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_scene_config PRIVATE talus_pipeline)
target_link_libraries(fuzz_raster_probe PRIVATE talus_ingest)
target_link_libraries(fuzz_mesh_read PRIVATE talus_mesh)
