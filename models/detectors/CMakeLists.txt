# The detector architectures (issue 5): centerpoint-pillar's config, its graph, pre-processing
# (pillarisation) and post-processing (decoding, NMS). Used by the trainer and the runtime.
mixsup_library(mixsup_detectors ROOM models
  SOURCES
    src/anchor_decode.cpp
    src/anchors.cpp
    src/architecture.cpp
    src/clean.cpp
    src/config.cpp
    src/decode.cpp
    src/inference.cpp
    src/pillarize.cpp
    src/refine.cpp
    src/suppress.cpp
  DEPS mixsup::nn mixsup::geometry Eigen3::Eigen)
add_library(mixsup::detectors ALIAS mixsup_detectors)
