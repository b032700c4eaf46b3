# talus_coupling: water entry and every NetCDF call of Talus.
file(GLOB TALUS_COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(talus_coupling STATIC ${TALUS_COUPLING_SOURCES})
target_include_directories(talus_coupling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(talus_coupling PUBLIC talus_dem PRIVATE netCDF::netcdf PkgConfig::NETCDF_CXX4 fmt::fmt)
