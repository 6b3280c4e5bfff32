# Libraries of this room (see README.md). Order matters: a library's dependencies come first.
add_subdirectory(memory)
add_subdirectory(stats)
add_subdirectory(concurrency)
add_subdirectory(pipeline)
# The DDS node, where Cyclone DDS is there (io/dds).
if(TARGET mixsup::dds)
  add_subdirectory(node)
endif()
