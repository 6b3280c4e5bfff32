# The node library's start-up pieces that need no network (frames and mounts).
if(NOT TARGET mixsup::node)
  return()
endif()
mixsup_test(node_frames_test
  SOURCES frames_test.cpp
  DEPS mixsup::node
  LABELS runtime)
