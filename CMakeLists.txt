cmake_minimum_required(VERSION 3.25)
project(mixsup VERSION 0.1.0 DESCRIPTION "Label-efficient LiDAR 3D detection" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Release means -O3 (CMake's default is -O3 already for GCC; say it so a preset cannot drift).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# A compiler cache makes a warm rebuild (CI on a machine that built before, a branch switch)
# cost minutes instead of a cold build's tens of minutes. Off: -DMIXSUP_CCACHE=OFF.
option(MIXSUP_CCACHE "Compile through ccache when it is installed" ON)
find_program(MIXSUP_CCACHE_PROGRAM ccache)
if(MIXSUP_CCACHE AND MIXSUP_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${MIXSUP_CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/toolchain)
include(flags)
include(rooms)

option(MIXSUP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MIXSUP_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(MIXSUP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()
if(MIXSUP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
# Cyclone DDS is needed by io/dds and the node only; the aarch64 build goes without it where
# Debian's arm64 package cannot be installed.
find_package(CycloneDDS QUIET)
message(STATUS "mixsup: target ${CMAKE_SYSTEM_PROCESSOR}, Cyclone DDS: ${CycloneDDS_FOUND}, "
               "sanitizers: '${MIXSUP_SANITIZE}', native: ${MIXSUP_NATIVE}")

# Order matters: a library's dependencies must be declared before it.
add_subdirectory(models)
add_subdirectory(io)
add_subdirectory(runtime)
add_subdirectory(offline)
if(MIXSUP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(MIXSUP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
