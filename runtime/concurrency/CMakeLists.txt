mixsup_library(mixsup_runtime_concurrency ROOM runtime
  SOURCES
    src/doorbell.cpp
    src/latest_queue.cpp
  DEPS mixsup::runtime_memory mixsup::runtime_stats mixsup::geometry)
add_library(mixsup::runtime_concurrency ALIAS mixsup_runtime_concurrency)
