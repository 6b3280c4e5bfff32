# Mixed-grained label sets: box and cluster labels, budgets, coarse-label noise, the three-click
# tool, annotation cost and the label-set file (README.md).
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()

mixsup_library(mixsup_labels ROOM offline
  SOURCES
    src/budget.cpp
    src/cluster.cpp
    src/label_set.cpp
    src/label_set_file.cpp
    src/noise.cpp
    src/pseudo_boxes.cpp
    src/random.cpp
    src/three_click.cpp
    src/truth.cpp
  DEPS mixsup::dataset mixsup::geometry
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
add_library(mixsup::labels ALIAS mixsup_labels)
