# Automatic coarse labels: image masks in (PNG or JSON), lifted to the LiDAR points, refined by
# Separability-Aware Refinement, out as a label set (README.md).
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()

mixsup_library(mixsup_autolabel ROOM offline
  SOURCES
    src/auto_labels.cpp
    src/lift.cpp
    src/mask_json.cpp
    src/mask_png.cpp
    src/masks.cpp
    src/sar.cpp
  DEPS mixsup::dataset mixsup::geometry mixsup::labels
  PRIVATE_DEPS mixsup::kitti nlohmann_json::nlohmann_json)
add_library(mixsup::autolabel ALIAS mixsup_autolabel)
# stb_image is compiled here with static linkage and its macros: keep it out of unity sources.
set_source_files_properties(src/mask_png.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
