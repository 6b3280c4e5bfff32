# Conversions and type names: pure code, runs everywhere (the aarch64 build under qemu too).
mixsup_test(dds_test
  SOURCES
    detections_test.cpp
    diagnostics_test.cpp
    entities_test.cpp
    point_cloud_test.cpp
    point_cloud_fuzz_test.cpp
    driver_layouts_test.cpp
    time_test.cpp
    type_names_test.cpp
  DEPS mixsup::dds
  LABELS io)
target_include_directories(dds_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Participants on loopback (Cyclone starts threads: skipped under qemu). Each process picks its
# own domain id from its pid, so parallel ctest runs do not hear each other.
mixsup_test(dds_loopback_test
  SOURCES loopback_test.cpp
  DEPS mixsup::dds mixsup::test_threads
  LABELS io)
target_include_directories(dds_loopback_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Heap calls of one take into a pre-sized sample, counted by interposition (its own binary:
# the counter replaces malloc for the whole process).
mixsup_test(dds_take_alloc_test
  SOURCES take_alloc_test.cpp
  DEPS mixsup::dds mixsup::test_threads mixsup::alloc_counter
  LABELS io)
target_include_directories(dds_take_alloc_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
