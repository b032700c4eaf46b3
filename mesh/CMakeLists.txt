# talus_mesh: every CGAL call of Talus lives in this stage's .cpp files.
file(GLOB TALUS_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(talus_mesh STATIC ${TALUS_MESH_SOURCES})
target_include_directories(talus_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_mesh PUBLIC talus_dem PRIVATE CGAL::CGAL fmt::fmt)

# talus_mesh_benchmark: meshing time, triangle count and error against the
# tolerance on a synthetic raster (bench/RESULTS.md, "Meshing"). Not built by
# default: cmake --build BUILD --target talus_mesh_benchmark.
add_executable(talus_mesh_benchmark EXCLUDE_FROM_ALL tools/terrain_mesh_benchmark.cpp)
target_link_libraries(talus_mesh_benchmark PRIVATE talus_mesh)

# talus_wall_index_benchmark: the engine's uniform triangle grid against
# CGAL's AABB tree on a terrain TIN (bench/RESULTS.md, "Wall index"). Not
# built by default: cmake --build BUILD --target talus_wall_index_benchmark.
add_executable(talus_wall_index_benchmark EXCLUDE_FROM_ALL tools/wall_index_benchmark.cpp)
target_link_libraries(talus_wall_index_benchmark PRIVATE talus_mesh CGAL::CGAL)
