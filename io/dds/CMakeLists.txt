# The DDS layer (docs/design.md "Contracts": DDS wire): ROS 2 compatible IDL, RAII wrappers of Cyclone DDS's
# participant / topic / writer / reader, and the allocation-free conversions between the wire
# messages and mixsup's points and detections. See README.md.

# idlc emits C. The generated code is third-party style code: it is built as its own small
# library without mixsup::flags (our warnings are per target, see toolchain/flags.cmake), and
# its headers reach our C++ as SYSTEM includes so -Wold-style-cast and friends stay quiet.
enable_language(C)

set(_mixsup_dds_idl
  builtin_interfaces
  std_msgs
  geometry_msgs
  sensor_msgs
  autoware_perception_msgs
  diagnostic_msgs
  mixsup_msgs)
set(_mixsup_dds_idl_files "")
set(_mixsup_dds_gen_sources "")
foreach(_name IN LISTS _mixsup_dds_idl)
  list(APPEND _mixsup_dds_idl_files ${CMAKE_CURRENT_SOURCE_DIR}/idl/${_name}.idl)
  list(APPEND _mixsup_dds_gen_sources ${CMAKE_CURRENT_BINARY_DIR}/${_name}.c)
endforeach()

# Makes the custom commands (outputs in this binary folder) and an INTERFACE target we do not
# link: linking it would compile the generated sources into every consumer.
idlc_generate(TARGET mixsup_dds_idl
  FILES ${_mixsup_dds_idl_files}
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl)

add_library(mixsup_dds_types STATIC ${_mixsup_dds_gen_sources})
add_dependencies(mixsup_dds_types mixsup_dds_idl_generate)
target_link_libraries(mixsup_dds_types PUBLIC CycloneDDS::ddsc)
# Installed, the generated headers sit in include/mixsup/idl (they include each other by bare name).
target_include_directories(mixsup_dds_types SYSTEM PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mixsup/idl>)
set_target_properties(mixsup_dds_types PROPERTIES MIXSUP_ROOM io)

mixsup_library(mixsup_dds ROOM io
  SOURCES
    src/detections.cpp
    src/diagnostics.cpp
    src/entities.cpp
    src/point_cloud.cpp
    src/sample.cpp
    src/time.cpp
  DEPS mixsup_dds_types CycloneDDS::ddsc mixsup::detectors mixsup::dataset mixsup::geometry)
add_library(mixsup::dds ALIAS mixsup_dds)

mixsup_install_library(mixsup_dds_types)
list(TRANSFORM _mixsup_dds_gen_sources REPLACE "\\.c$" ".h" OUTPUT_VARIABLE _mixsup_dds_gen_headers)
install(FILES ${_mixsup_dds_gen_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mixsup/idl
        COMPONENT development)
install(FILES ${_mixsup_dds_idl_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/mixsup/idl
        COMPONENT runtime)
