mixsup_library(mixsup_sim ROOM offline
  SOURCES
    src/appearance.cpp
    src/clutter.cpp
    src/ground.cpp
    src/camera.cpp
    src/intensity_census.cpp
    src/mask_faults.cpp
    src/objects.cpp
    src/presets.cpp
    src/primitive.cpp
    src/scene.cpp
    src/sensor.cpp
  DEPS mixsup::dataset mixsup::geometry Eigen3::Eigen)
add_library(mixsup::sim ALIAS mixsup_sim)
# Kept out of the unity sources so the existing sources keep their batches (several define
# their own kPi in anonymous namespaces).
set_source_files_properties(src/camera.cpp src/mask_faults.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
