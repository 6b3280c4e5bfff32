# Learning on top of the one forward in models/nn: backward of every layer, initialisation and
# optimisers (issue 4, section 2). Offline only: it may allocate and throw.
mixsup_library(mixsup_train_nn ROOM offline
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/nn/include
  SOURCES
    nn/src/backward_conv.cpp
    nn/src/backward_layers.cpp
    nn/src/backward_pillars.cpp
    nn/src/init.cpp
    nn/src/optim.cpp
  DEPS mixsup::nn Eigen3::Eigen)
add_library(mixsup::train_nn ALIAS mixsup_train_nn)

# MixSup center-based assignment, the CenterPoint losses and training augmentation
# (assign/README.md; issue 5, section 2).
mixsup_library(mixsup_train_assign ROOM offline
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/assign/include
  SOURCES
    assign/src/anchor_assign.cpp
    assign/src/anchor_loss.cpp
    assign/src/anchor_point_counts.cpp
    assign/src/assign.cpp
    assign/src/augment.cpp
    assign/src/bev_index.cpp
    assign/src/gt_database.cpp
    assign/src/head_geometry.cpp
    assign/src/loss.cpp
    assign/src/object_noise.cpp
    assign/src/proposal_assign.cpp
    assign/src/refine_loss.cpp
    assign/src/sample.cpp
    assign/src/sensor_augment.cpp
  DEPS mixsup::geometry mixsup::dataset mixsup::labels mixsup::detectors)
add_library(mixsup::train_assign ALIAS mixsup_train_assign)

# Data-parallel training over several processes (issue 27, section 3): the exchange the trainer
# sees (no MPI in it), and the World `mixsup train` starts: MPI's under mpirun when the build has
# MPI, else this process alone. MIXSUP_MPI=OFF, no MPI found or a cross build (whose MPI would
# be the host's): everything builds and trains as one process.
mixsup_library(mixsup_train_dist ROOM offline
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/dist/include
  SOURCES dist/src/gradient_exchange.cpp
  DEPS mixsup::train_nn)
add_library(mixsup::train_dist ALIAS mixsup_train_dist)
option(MIXSUP_MPI "Data-parallel training over MPI (mpirun -np N mixsup train) when MPI is found"
       ON)
set(MIXSUP_WITH_MPI OFF CACHE INTERNAL "MPI found and used (tests/offline/cli registers its tests)")
if(MIXSUP_MPI AND NOT CMAKE_CROSSCOMPILING)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only; the C++ bindings are deprecated
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(MIXSUP_WITH_MPI ON CACHE INTERNAL "")
  else()
    message(STATUS "mixsup: no MPI (libopenmpi-dev): training runs as one process")
  endif()
endif()
# EXCLUDE_FROM_ALL: built for the mixsup program that links it, and no library a package would
# ship, so such a package needs no MPI to be found.
if(MIXSUP_WITH_MPI)
  mixsup_library(mixsup_train_world ROOM offline EXCLUDE_FROM_ALL
    INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/dist/include
    SOURCES dist/src/world_mpi.cpp
    DEPS mixsup::train_dist
    PRIVATE_DEPS MPI::MPI_CXX)
else()
  mixsup_library(mixsup_train_world ROOM offline EXCLUDE_FROM_ALL
    INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/dist/include
    SOURCES dist/src/world_local.cpp
    DEPS mixsup::train_dist)
endif()
add_library(mixsup::train_world ALIAS mixsup_train_world)

# The network container's learning side: GraphTrainer (training / eval forward, backward,
# data-parallel replicas, checkpoints) and export to the frozen-weights file.
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()
if(NOT TARGET Threads::Threads)
  find_package(Threads REQUIRED)
endif()
mixsup_library(mixsup_train_graph ROOM offline
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/graph/include
  SOURCES
    graph/src/backward.cpp
    graph/src/checkpoint.cpp
    graph/src/executor.cpp
    graph/src/graph_export.cpp
    graph/src/graph_trainer.cpp
    graph/src/optimiser.cpp
    graph/src/replica_exchange.cpp
    graph/src/ops/activations.cpp
    graph/src/ops/concat.cpp
    graph/src/ops/conv2d.cpp
    graph/src/ops/conv_transpose2d.cpp
    graph/src/ops/input.cpp
    graph/src/ops/linear.cpp
    graph/src/ops/pillar_max.cpp
    graph/src/ops/registry.cpp
    graph/src/ops/scatter_to_bev.cpp
  DEPS mixsup::train_nn mixsup::train_dist mixsup::nn mixsup::weights
       nlohmann_json::nlohmann_json Threads::Threads)
add_library(mixsup::train_graph ALIAS mixsup_train_graph)
# One op, one file (as models/nn): the same names in each file's anonymous namespace.
file(GLOB _train_op_sources ${CMAKE_CURRENT_SOURCE_DIR}/graph/src/ops/*.cpp)
set_source_files_properties(${_train_op_sources} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# The detector training loop (issue 5, section 2): training data in memory, batches prepared
# on 2 threads, MixSup assignment and losses, GraphTrainer steps, checkpoints, export.
mixsup_library(mixsup_train_loop ROOM offline
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/loop/include
  SOURCES
    loop/src/prepared_batch.cpp
    loop/src/refine_train.cpp
    loop/src/train_loop.cpp
    loop/src/training_data.cpp
  DEPS mixsup::train_graph mixsup::train_dist mixsup::train_assign mixsup::detectors mixsup::model
       mixsup::kitti mixsup::labels nlohmann_json::nlohmann_json Threads::Threads)
add_library(mixsup::train_loop ALIAS mixsup_train_loop)
