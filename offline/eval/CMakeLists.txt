# KITTI-style average precision: the devkit's rules on rotated BEV / 3-D IoU, KITTI result
# files, the table and the JSON summary (README.md).
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()

mixsup_library(mixsup_eval ROOM offline
  SOURCES
    src/average_precision.cpp
    src/config.cpp
    src/devkit.cpp
    src/devkit_files.cpp
    src/devkit_overlap.cpp
    src/devkit_report.cpp
    src/devkit_rows.cpp
    src/evaluate.cpp
    src/heading.cpp
    src/operating_points.cpp
    src/panoptic.cpp
    src/protocol_file.cpp
    src/report.cpp
    src/result_files.cpp
  DEPS mixsup::dataset mixsup::geometry mixsup::kitti
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
add_library(mixsup::eval ALIAS mixsup_eval)
