mixsup_library(mixsup_sim ROOM offline
  SOURCES
    src/appearance.cpp
    src/clutter.cpp
    src/ground.cpp
    src/intensity_census.cpp
    src/objects.cpp
    src/presets.cpp
    src/primitive.cpp
    src/scene.cpp
    src/sensor.cpp
  DEPS mixsup::dataset mixsup::geometry Eigen3::Eigen)
add_library(mixsup::sim ALIAS mixsup_sim)
