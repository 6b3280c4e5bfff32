mixsup_library(mixsup_runtime_memory ROOM runtime
  SOURCES
    src/arena.cpp
    src/memory_plan.cpp)
add_library(mixsup::runtime_memory ALIAS mixsup_runtime_memory)
