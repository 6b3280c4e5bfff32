if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()

mixsup_executable(mixsup ROOM offline
  SOURCES
    src/main.cpp
    src/cmd_labels.cpp
    src/cmd_render.cpp
    src/cmd_sim.cpp
    src/cmd_stats.cpp
    src/cmd_train.cpp
    src/cmd_detect.cpp
    src/cmd_eval.cpp
    src/cmd_operating_points.cpp
    src/cmd_export.cpp
    src/cmd_compare.cpp
    src/cmd_pseudo.cpp
    src/cmd_autolabel.cpp
    src/cmd_pq.cpp
  DEPS mixsup::kitti mixsup::labels mixsup::autolabel mixsup::render mixsup::sim mixsup::train_loop
       mixsup::train_world mixsup::train_graph mixsup::model mixsup::detectors mixsup::eval nlohmann_json::nlohmann_json CLI11::CLI11)

# annotate: the browser annotator, where cpp-httplib is there (not in the vehicle's build).
if(TARGET mixsup::annotate)
  target_sources(mixsup PRIVATE src/cmd_annotate.cpp)
  target_link_libraries(mixsup PRIVATE mixsup::annotate)
  target_compile_definitions(mixsup PRIVATE MIXSUP_WITH_ANNOTATE)
endif()

# replay / listen: the DDS side of the tool, where Cyclone DDS is there.
if(TARGET mixsup::dds)
  target_sources(mixsup PRIVATE src/cmd_replay.cpp src/cmd_listen.cpp src/dds_common.cpp)
  target_link_libraries(mixsup PRIVATE mixsup::dds)
  target_compile_definitions(mixsup PRIVATE MIXSUP_WITH_DDS)
endif()

if(NOT MIXSUP_VEHICLE_ONLY)
  install(TARGETS mixsup RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endif()
