# Tensor views and the one forward of every layer (docs/design.md "Contracts": One forward): the trainer and
# the runtime both call these kernels on memory they own.
mixsup_library(mixsup_nn ROOM models
  SOURCES
    src/conv.cpp
    src/frozen_graph.cpp
    src/gemm.cpp
    src/graph.cpp
    src/layers.cpp
    src/ops/activations.cpp
    src/ops/concat.cpp
    src/ops/conv2d.cpp
    src/ops/conv_transpose2d.cpp
    src/ops/input.cpp
    src/ops/linear.cpp
    src/ops/pillar_max.cpp
    src/ops/registry.cpp
    src/ops/scatter_to_bev.cpp
    src/pillars.cpp
  DEPS Eigen3::Eigen)
add_library(mixsup::nn ALIAS mixsup_nn)
# One op, one file: each defines plan() and forward() under the same names in its own anonymous
# namespace, so the op files stay out of the unity build.
file(GLOB _nn_op_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/ops/*.cpp)
set_source_files_properties(${_nn_op_sources} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
