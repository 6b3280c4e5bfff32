# Declares one library in room FROM that depends on one in room TO (or, with TO=external, on a
# third-party target) through mixsup_library, so configuring succeeds or fails by the rules.
cmake_minimum_required(VERSION 3.25)
project(layering_rules LANGUAGES CXX)
list(APPEND CMAKE_MODULE_PATH ${MIXSUP_TOOLCHAIN_DIR})
include(flags)
include(rooms)
if(TO STREQUAL "external")
  add_library(some_external INTERFACE)
  set(dep some_external)
else()
  mixsup_library(dep_in_${TO} ROOM ${TO} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/empty.cpp)
  set(dep dep_in_${TO})
endif()
mixsup_library(lib_in_${FROM} ROOM ${FROM} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/empty.cpp
               DEPS ${dep})
