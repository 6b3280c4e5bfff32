mixsup_test(nn_test
  SOURCES
    conv_test.cpp
    graph_test.cpp
    layers_test.cpp
    op_registry_test.cpp
  DEPS mixsup::nn
  LABELS models)

# A binary of its own: the allocator interposition must not change the other suites.
mixsup_test(nn_alloc_test
  SOURCES
    graph_alloc_test.cpp
    nn_alloc_test.cpp
  DEPS mixsup::nn mixsup::alloc_counter
  LABELS models)
