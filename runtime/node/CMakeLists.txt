# The in-vehicle DDS node (issue 7): the pipeline between a PointCloud2 reader and a
# DetectedObjects writer, its status line and topic, and the mixsup-node program.
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

mixsup_library(mixsup_node ROOM runtime
  SOURCES
    src/frames.cpp
    src/node.cpp
    src/report.cpp
    src/thread_setup.cpp
  DEPS mixsup::runtime_pipeline mixsup::dds mixsup::model Threads::Threads)
add_library(mixsup::node ALIAS mixsup_node)
# Node::Dds holds a type of node.cpp's anonymous namespace, which g++ flags
# (-Wsubobject-linkage) once the file is included into a unity source.
set_source_files_properties(src/node.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

mixsup_executable(mixsup-node ROOM runtime
  SOURCES app/main.cpp
  DEPS mixsup::node CLI11::CLI11)

install(TARGETS mixsup-node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mixsup/config COMPONENT runtime)
install(FILES weights/centerpoint_pillar_mixsup.mixsupw
        DESTINATION ${CMAKE_INSTALL_DATADIR}/mixsup/weights COMPONENT runtime)
