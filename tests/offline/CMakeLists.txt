# offline/sim: scene generation and the ray-cast sensor.
mixsup_test(sim_test
  SOURCES
    sim/primitive_test.cpp
    sim/scene_test.cpp
    sim/sensor_test.cpp
    sim/splits_test.cpp
    sim/street_test.cpp
  DEPS mixsup::sim mixsup::geometry mixsup::kitti
  LABELS offline)
target_compile_definitions(sim_test PRIVATE
  MIXSUP_KITTI_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/kitti")

add_subdirectory(labels)
add_subdirectory(autolabel)
add_subdirectory(render)
add_subdirectory(cli)
add_subdirectory(train)
add_subdirectory(eval)
add_subdirectory(experiments)
if(TARGET mixsup::annotate)
  add_subdirectory(annotate)
endif()
