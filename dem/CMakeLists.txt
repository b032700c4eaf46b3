# talus_dem: the run-out engine. Depends on Eigen and OpenMP only, never on
# GDAL, CGAL or NetCDF (checked by tests/dem/CMakeLists.txt).
file(GLOB TALUS_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(talus_dem STATIC ${TALUS_DEM_SOURCES})
target_include_directories(talus_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
