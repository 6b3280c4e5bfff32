# offline/train/nn: finite-difference gradient checks of every backward, init and optimisers.
mixsup_test(train_nn_test
  SOURCES
    nn/backward_conv_test.cpp
    nn/backward_layers_test.cpp
    nn/composed_test.cpp
    nn/optim_test.cpp
  DEPS mixsup::train_nn mixsup::nn
  LABELS offline)

add_subdirectory(assign)

# offline/train/graph: the network container (trainer, checkpoints, export, toy task).
mixsup_test(train_graph_test
  SOURCES
    graph/checkpoint_test.cpp
    graph/export_test.cpp
    graph/golden_test.cpp
    graph/graph_trainer_test.cpp
    graph/toy_task_test.cpp
  DEPS mixsup::train_graph mixsup::train_nn mixsup::nn mixsup::weights mixsup::test_threads
       mixsup::test_golden
  LABELS offline)
add_subdirectory(loop)

# offline/train/dist: the replica split over ranks and the exchange (ranks as threads; the
# mpirun tests are tests/offline/cli's cli.mpi_*).
mixsup_test(train_dist_test
  SOURCES dist/gradient_exchange_test.cpp
  DEPS mixsup::train_dist mixsup::test_thread_exchange mixsup::test_threads
  LABELS offline)
