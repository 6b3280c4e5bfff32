# The frozen-weights file (docs/design.md "Contracts": Frozen weights): writer, validating reader (mmap with a
# read fallback) and batch-norm folding at export. Layout: README.md.
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()

mixsup_library(mixsup_weights ROOM io
  SOURCES
    src/crc32.cpp
    src/fold.cpp
    src/reader.cpp
    src/writer.cpp
  DEPS mixsup::nn
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
add_library(mixsup::weights ALIAS mixsup_weights)
