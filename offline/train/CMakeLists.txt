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
