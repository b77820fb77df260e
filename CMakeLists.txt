cmake_minimum_required(VERSION 3.16)
project(talus VERSION 0.1.0 LANGUAGES C CXX)

# One build; Kokkos picks the backend (OpenMP, CUDA or HIP). The presets in
# CMakePresets.json point at the Kokkos that cmake/bootstrap.sh builds in
# .deps/; a Kokkos of your own is taken through Kokkos_ROOT or CMAKE_PREFIX_PATH.
set(CMAKE_CXX_STANDARD 17 CACHE STRING "C++ standard (Kokkos may raise it)")
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TALUS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TALUS_BUILD_HOST_TESTS "Build the suites of host-only code too (off: the Kokkos suites only)" ON)
option(TALUS_BUILD_BENCH "Build the benchmarks" ON)
option(TALUS_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

find_package(Kokkos REQUIRED)
include(cmake/CheckKokkosViewMove.cmake)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Eigen is host-only in talus (core/): keep nvcc and hipcc from annotating it
# for the device, which only yields warnings and slower compiles.
add_compile_definitions(EIGEN_NO_CUDA EIGEN_NO_HIP)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_library(VORO_LIBRARY NAMES voro++ REQUIRED)
find_path(VORO_INCLUDE_DIR NAMES voro++/voro++.hh REQUIRED)
add_library(talus_voro INTERFACE)
target_link_libraries(talus_voro INTERFACE ${VORO_LIBRARY})
target_include_directories(talus_voro SYSTEM INTERFACE ${VORO_INCLUDE_DIR})

include(cmake/TalusWarnings.cmake)

add_subdirectory(kernels)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(app)

if(TALUS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TALUS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
