# talus_ingest: every GDAL call of Talus lives in this stage's .cpp files.
file(GLOB TALUS_INGEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(talus_ingest STATIC ${TALUS_INGEST_SOURCES})
target_include_directories(talus_ingest PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_ingest PUBLIC talus_dem PRIVATE GDAL::GDAL fmt::fmt)

# talus_make_demo_scene: writes the demo scene's rasters and release polygon
# (configs/demo/, committed). Not built by default:
#   cmake --build BUILD --target talus_make_demo_scene && BUILD/talus_make_demo_scene configs/demo
add_executable(talus_make_demo_scene EXCLUDE_FROM_ALL tools/make_demo_scene.cpp)
target_link_libraries(talus_make_demo_scene PRIVATE GDAL::GDAL)
