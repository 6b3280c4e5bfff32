mixsup_test(runtime_test
  SOURCES
    arena_test.cpp
    doorbell_test.cpp
    latency_histogram_test.cpp
    latest_queue_test.cpp
    slot_pool_test.cpp
    spsc_ring_test.cpp
  DEPS mixsup::runtime_memory mixsup::runtime_stats mixsup::runtime_concurrency mixsup::test_threads
  LABELS runtime)

# A binary of its own: the allocator and mutex interposition must not change the other suites.
mixsup_test(runtime_hot_path_test
  SOURCES hot_path_test.cpp
  DEPS mixsup::runtime_memory mixsup::runtime_stats mixsup::runtime_concurrency mixsup::test_threads
       mixsup::alloc_counter mixsup::mutex_counter
  LABELS runtime)

add_subdirectory(pipeline)
add_subdirectory(node)
