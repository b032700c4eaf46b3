# Talus: DEM run-out of rock-slope failures into water (see README.md).
#
# One library per pipeline stage, dependencies pointing one way:
#   talus_dem       Eigen, OpenMP only (the run-out engine)
#   talus_ingest    GDAL            (+ dem types)
#   talus_mesh      CGAL            (+ dem types)
#   talus_coupling  netCDF          (+ dem types)
#   talus_pipeline  everything above, plus toml++, CLI11, spdlog, HDF5
# The executable is placed at build/talus.
cmake_minimum_required(VERSION 3.25)
project(talus VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Portable optimisation level: x86-64-v2 (SSE4.2, POPCNT) runs on every x86-64
# machine built since about 2009, so a binary built here runs on CI and users'
# machines alike. -O3 for the hot loops of the engine.
set(TALUS_ARCH_FLAGS "-march=x86-64-v2" CACHE STRING "Target architecture flags")
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra ${TALUS_ARCH_FLAGS})

option(TALUS_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
if(TALUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer harnesses (fuzz/): clang only; the libraries get coverage instrumentation.
option(TALUS_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(TALUS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TALUS_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# A clean build in less CPU time: the libraries but talus_dem as unity builds
# (several .cpp files compiled as one, so their common headers are read once),
# the test executables with precompiled headers (tests/CMakeLists.txt). A clean
# Release build took 627 s of CPU instead of 1018 s, the sanitizer build about
# two thirds of its time (2026-12-13; the README, "What CI runs"). talus_dem is
# left out, so the engine's hot loops are compiled exactly as without it. For
# editing one file at a time, -DTALUS_BATCHED_BUILD=OFF recompiles that file
# alone instead of its batch. File-local helpers need distinct names within a
# library (two anonymous-namespace functions of one name in two files of one
# library collide in a unity build).
option(TALUS_BATCHED_BUILD "Unity builds of the libraries but dem, precompiled headers for the tests" ON)

# Before find_package(CGAL): CGAL's config declares BUILD_TESTING OFF otherwise.
include(CTest)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(GDAL REQUIRED)
find_package(CGAL REQUIRED)
find_package(netCDF REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF_CXX4 REQUIRED IMPORTED_TARGET netcdf-cxx4)
find_package(HDF5 REQUIRED COMPONENTS C CXX HL)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_subdirectory(dem)
add_subdirectory(ingest)
add_subdirectory(mesh)
add_subdirectory(coupling)
add_subdirectory(pipeline)
add_subdirectory(bench)
if(TALUS_BATCHED_BUILD)
  set_target_properties(talus_ingest talus_mesh talus_coupling talus_pipeline talus_bench PROPERTIES UNITY_BUILD ON)
endif()
if(TALUS_FUZZ)
  add_subdirectory(fuzz)
endif()

if(BUILD_TESTING)
  find_package(Catch2 3 REQUIRED)
  add_subdirectory(tests)
endif()
