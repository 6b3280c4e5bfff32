# A detector and its frozen weights together: the config as JSON, and loading a weights file
# into a checked FrozenDetector (config + graph + tensors). Shared by the runtime and the
# offline tool.
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()

mixsup_library(mixsup_model ROOM io
  SOURCES
    src/config_json.cpp
    src/detector_file.cpp
  DEPS mixsup::detectors mixsup::weights mixsup::nn
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
add_library(mixsup::model ALIAS mixsup_model)
