# talus_ingest: every GDAL call of Talus lives in this stage's .cpp files.
file(GLOB TALUS_INGEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(talus_ingest STATIC ${TALUS_INGEST_SOURCES})
target_include_directories(talus_ingest PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_ingest PUBLIC talus_dem PRIVATE GDAL::GDAL fmt::fmt)
