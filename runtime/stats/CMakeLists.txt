mixsup_library(mixsup_runtime_stats ROOM runtime
  SOURCES
    src/latency_histogram.cpp
    src/runtime_stats.cpp)
add_library(mixsup::runtime_stats ALIAS mixsup_runtime_stats)
