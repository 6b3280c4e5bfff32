mixsup_test(detectors_test
  SOURCES
    anchor_test.cpp
    architecture_test.cpp
    clean_test.cpp
    config_test.cpp
    decode_test.cpp
    pillarize_test.cpp
    refine_test.cpp
  DEPS mixsup::detectors
  LABELS models)

# A binary of its own: the allocator interposition must not change the other suites.
mixsup_test(detectors_alloc_test
  SOURCES detectors_alloc_test.cpp
  DEPS mixsup::detectors mixsup::alloc_counter
  LABELS models)
