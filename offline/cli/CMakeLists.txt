if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

mixsup_executable(mixsup ROOM offline
  SOURCES
    src/main.cpp
    src/cmd_labels.cpp
    src/cmd_render.cpp
    src/cmd_sim.cpp
    src/cmd_stats.cpp
  DEPS mixsup::kitti mixsup::labels mixsup::render mixsup::sim CLI11::CLI11)
