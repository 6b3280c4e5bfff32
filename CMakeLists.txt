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
include(GNUInstallDirs)
include(flags)
include(rooms)

option(MIXSUP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MIXSUP_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The aarch64 build is the vehicle's: models, io and runtime with their tests. offline's
# libraries are still built where a runtime test links them (the train-to-runtime parity tests);
# the offline tool and offline's own tests are left to the native builds.
option(MIXSUP_VEHICLE_ONLY "Build and test only what runs on the vehicle (models, io, runtime)"
       OFF)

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
               "sanitizers: '${MIXSUP_SANITIZE}', native: ${MIXSUP_NATIVE}, "
               "vehicle only: ${MIXSUP_VEHICLE_ONLY}")

# Order matters: a library's dependencies must be declared before it.
add_subdirectory(models)
add_subdirectory(io)
add_subdirectory(runtime)
if(MIXSUP_VEHICLE_ONLY)
  add_subdirectory(offline EXCLUDE_FROM_ALL)
else()
  add_subdirectory(offline)
endif()
if(MIXSUP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(MIXSUP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The installed package (cmake --install): libraries, headers, programs, the IDL and the Cyclone
# configs; find_package(mixsup) through mixsupConfig.cmake, pkg-config through mixsup.pc. The
# version is project()'s above, the one place it is written.
include(CMakePackageConfigHelpers)
set(MIXSUP_PACKAGE_WITH_DDS ${CycloneDDS_FOUND})
if(NOT MIXSUP_PACKAGE_WITH_DDS)
  set(MIXSUP_PACKAGE_WITH_DDS FALSE)
endif()
if(TARGET mixsup_annotate)
  set(MIXSUP_PACKAGE_WITH_ANNOTATE TRUE)
else()
  set(MIXSUP_PACKAGE_WITH_ANNOTATE FALSE)
endif()
set(MIXSUP_BUILD_DESCRIPTION "${CMAKE_BUILD_TYPE} for ${CMAKE_SYSTEM_PROCESSOR}")
set(_mixsup_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/mixsup)
install(EXPORT mixsupTargets NAMESPACE mixsup:: DESTINATION ${_mixsup_cmake_dir}
        COMPONENT development)
configure_package_config_file(toolchain/mixsupConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mixsupConfig.cmake
  INSTALL_DESTINATION ${_mixsup_cmake_dir}
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mixsupConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mixsupConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/mixsupConfigVersion.cmake
        DESTINATION ${_mixsup_cmake_dir} COMPONENT development)
# Static libraries: pkg-config needs each one, a library before those it uses.
set(_mixsup_pc_libs "")
foreach(_lib runtime_pipeline runtime_memory runtime_stats runtime_concurrency model detectors
             weights nn dataset geometry)
  string(APPEND _mixsup_pc_libs " -lmixsup_${_lib}")
endforeach()
string(STRIP "${_mixsup_pc_libs}" MIXSUP_PC_LIBS)
configure_file(toolchain/mixsup.pc.in ${CMAKE_CURRENT_BINARY_DIR}/mixsup.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mixsup.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
        COMPONENT development)
