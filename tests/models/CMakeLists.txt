mixsup_test(geometry_test
  SOURCES
    geometry/box_test.cpp
    geometry/iou_test.cpp
    geometry/iou_monte_carlo_test.cpp
    geometry/nms_test.cpp
    geometry/points_in_box_test.cpp
  DEPS mixsup::geometry
  LABELS models)

# A binary of its own: the allocator interposition must not change the other suites.
mixsup_test(geometry_alloc_test
  SOURCES geometry/geometry_alloc_test.cpp
  DEPS mixsup::geometry mixsup::alloc_counter
  LABELS models)

add_subdirectory(nn)
add_subdirectory(detectors)
