# The folder rules of docs/design.md ("Rooms"), enforced by the build: every mixsup library declares its room,
# and a dependency that breaks the direction models <- io <- runtime, models <- io <- offline
# stops configuration. Headers live under <library>/include, and a target sees only the include
# folders of what it links, so a wrong #include fails to compile as well.

set(MIXSUP_ROOMS models io runtime offline tests bench)
set(_mixsup_room_may_use_models models)
set(_mixsup_room_may_use_io models io)
set(_mixsup_room_may_use_runtime models io runtime)
set(_mixsup_room_may_use_offline models io offline)
set(_mixsup_room_may_use_tests models io runtime offline tests bench)
set(_mixsup_room_may_use_bench models io runtime offline tests bench)
# Third-party targets a room may link. models is pure math on Eigen.
set(_mixsup_room_external_models Eigen3::Eigen)

function(_mixsup_check_deps target room)
  if(NOT room IN_LIST MIXSUP_ROOMS)
    message(FATAL_ERROR "${target}: unknown room '${room}' (rooms: ${MIXSUP_ROOMS})")
  endif()
  foreach(dep IN LISTS ARGN)
    if(dep MATCHES "^-" OR dep MATCHES "^\\$<")
      continue()
    endif()
    set(dep_room "")
    if(TARGET ${dep})
      get_target_property(_aliased ${dep} ALIASED_TARGET)
      if(_aliased)
        set(dep ${_aliased})
      endif()
      get_target_property(dep_room ${dep} MIXSUP_ROOM)
    endif()
    if(dep_room)
      if(NOT dep_room IN_LIST _mixsup_room_may_use_${room})
        message(FATAL_ERROR
          "${target} (room ${room}) may not depend on ${dep} (room ${dep_room}): "
          "${room} may use ${_mixsup_room_may_use_${room}} (docs/design.md, Rooms)")
      endif()
    elseif(DEFINED _mixsup_room_external_${room} AND NOT dep IN_LIST _mixsup_room_external_${room})
      message(FATAL_ERROR
        "${target} (room ${room}) may not link ${dep}: ${room} may use only "
        "${_mixsup_room_external_${room}} outside mixsup")
    endif()
  endforeach()
endfunction()

# mixsup_library(<name> ROOM <room> [SOURCES ...] [DEPS ...] [PRIVATE_DEPS ...] [EXCLUDE_FROM_ALL])
# Public headers: ${CMAKE_CURRENT_SOURCE_DIR}/include (when it exists). A library without
# sources becomes an INTERFACE library.
function(mixsup_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "EXCLUDE_FROM_ALL" "ROOM;INCLUDE_DIR"
                        "SOURCES;DEPS;PRIVATE_DEPS")
  if(NOT arg_ROOM)
    message(FATAL_ERROR "mixsup_library(${name}): ROOM is required")
  endif()
  _mixsup_check_deps(${name} ${arg_ROOM} ${arg_DEPS} ${arg_PRIVATE_DEPS})
  if(NOT arg_INCLUDE_DIR)
    set(arg_INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
  set(_exclude "")
  if(arg_EXCLUDE_FROM_ALL)
    set(_exclude EXCLUDE_FROM_ALL)
  endif()
  # The include folder is the source tree's in a build and <prefix>/include once installed.
  set(_includes $<BUILD_INTERFACE:${arg_INCLUDE_DIR}>
                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(arg_SOURCES)
    add_library(${name} STATIC ${_exclude} ${arg_SOURCES})
    target_link_libraries(${name} PUBLIC ${arg_DEPS} PRIVATE ${arg_PRIVATE_DEPS} mixsup::flags)
    if(EXISTS ${arg_INCLUDE_DIR})
      target_include_directories(${name} PUBLIC ${_includes})
    endif()
  else()
    add_library(${name} INTERFACE ${_exclude})
    target_link_libraries(${name} INTERFACE ${arg_DEPS})
    target_include_directories(${name} INTERFACE ${_includes})
  endif()
  if(NOT arg_EXCLUDE_FROM_ALL AND NOT arg_ROOM MATCHES "^(tests|bench)$"
     AND NOT (MIXSUP_VEHICLE_ONLY AND arg_ROOM STREQUAL "offline"))
    mixsup_install_library(${name})
    if(EXISTS ${arg_INCLUDE_DIR})
      install(DIRECTORY ${arg_INCLUDE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
              COMPONENT development)
    endif()
  endif()
  set_target_properties(${name} PROPERTIES MIXSUP_ROOM ${arg_ROOM})
endfunction()

# mixsup_install_library(<target>): installs a library into the package's export set; installed
# it is mixsup::<name without the mixsup_ prefix>, the name of its alias in the build tree.
function(mixsup_install_library name)
  string(REGEX REPLACE "^mixsup_" "" _export ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${_export})
  install(TARGETS ${name} EXPORT mixsupTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
endfunction()

# mixsup_executable(<name> ROOM <room> SOURCES ... [DEPS ...])
function(mixsup_executable name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "ROOM" "SOURCES;DEPS")
  _mixsup_check_deps(${name} ${arg_ROOM} ${arg_DEPS})
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE ${arg_DEPS} mixsup::flags)
  set_target_properties(${name} PROPERTIES MIXSUP_ROOM ${arg_ROOM})
endfunction()

# mixsup_test(<name> SOURCES ... [DEPS ...] [LABELS ...] [LONG <gtest pattern> ...]): a GoogleTest
# binary whose tests ctest lists one by one (also under the cross-compiling emulator). The tests
# that LONG names (gtest filter patterns such as Suite.Name) are labelled `long` instead: too slow
# under a sanitizer or an emulator, so the asan and aarch64 test presets leave them to
# `toolchain/test-all --long`; dev runs them always.
function(mixsup_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;DEPS;LABELS;LONG")
  mixsup_executable(${name} ROOM tests SOURCES ${arg_SOURCES} DEPS ${arg_DEPS} GTest::gtest_main)
  if(NOT arg_LONG)
    gtest_discover_tests(${name}
      DISCOVERY_TIMEOUT 120
      PROPERTIES LABELS "${arg_LABELS}" TIMEOUT 600)
    return()
  endif()
  list(JOIN arg_LONG ":" _long)
  # One label only: the discovery script of CMake 3.25 splits a label list into separate
  # property arguments.
  gtest_discover_tests(${name}
    TEST_FILTER "-${_long}"
    DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS "${arg_LABELS}" TIMEOUT 600)
  gtest_discover_tests(${name}
    TEST_FILTER "${_long}"
    DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS long TIMEOUT 900)
endfunction()
