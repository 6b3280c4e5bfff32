# offline/train/nn: finite-difference gradient checks of every backward, init and optimisers.
mixsup_test(train_nn_test
  SOURCES
    nn/backward_conv_test.cpp
    nn/backward_layers_test.cpp
    nn/composed_test.cpp
    nn/optim_test.cpp
  DEPS mixsup::train_nn mixsup::nn
  LABELS offline)
