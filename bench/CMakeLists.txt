# talus_bench: benchmark scenes built in code, run by `talus bench NAME`
# (see bench/RESULTS.md for the scenes and the figures).
file(GLOB TALUS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(talus_bench STATIC ${TALUS_BENCH_SOURCES})
target_include_directories(talus_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_bench PUBLIC talus_dem PRIVATE talus_mesh fmt::fmt)

# talus_bench_run: the benchmarks without the pipeline (same code as
# `talus bench`), handy for profiling.
add_executable(talus_bench_run tools/bench_main.cpp)
target_link_libraries(talus_bench_run PRIVATE talus_bench)

# talus_bench_minimal: the engine compiled with TALUS_MINIMAL_ENGINE, whose
# contact and effect registries hold only the undamped linear law (no shear
# spring, no rolling) and gravity, running the same scenes (meshes built in
# code, without the STL round trip, so that it needs no CGAL). Compared with
# the full engine with those effects switched off, it prices "off" against
# "not there". Not built by default.
file(GLOB TALUS_BENCH_DEM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/dem/*.cpp)
add_executable(talus_bench_minimal EXCLUDE_FROM_ALL tools/bench_main.cpp ${TALUS_BENCH_SOURCES} ${TALUS_BENCH_DEM_SOURCES})
target_include_directories(talus_bench_minimal PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(talus_bench_minimal PRIVATE TALUS_MINIMAL_ENGINE TALUS_BENCH_WITHOUT_MESH_IO)
target_link_libraries(talus_bench_minimal PRIVATE Eigen3::Eigen OpenMP::OpenMP_CXX)
