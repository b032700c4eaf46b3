# talus_mesh: every CGAL call of Talus lives in this stage's .cpp files.
file(GLOB TALUS_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(talus_mesh STATIC ${TALUS_MESH_SOURCES})
target_include_directories(talus_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_mesh PUBLIC talus_dem PRIVATE CGAL::CGAL fmt::fmt)
