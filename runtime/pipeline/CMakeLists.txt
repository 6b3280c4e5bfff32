# The pipeline (issue 6, section 3): one frozen model, one arena, the frame and detection pools
# and a worker; and mixsup-runtime, the program that prints the plan and benchmarks a data set.
if(NOT TARGET Threads::Threads)
  find_package(Threads REQUIRED)
endif()
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

mixsup_library(mixsup_runtime_pipeline ROOM runtime
  SOURCES
    src/pipeline.cpp
  DEPS mixsup::runtime_memory mixsup::runtime_stats mixsup::runtime_concurrency
       mixsup::detectors mixsup::model mixsup::nn Threads::Threads)
add_library(mixsup::runtime_pipeline ALIAS mixsup_runtime_pipeline)

# mixsup::runtime: what a program that embeds the detector links (the pipeline and the loader of
# frozen weights); examples/embed_runtime finds it installed with find_package(mixsup).
mixsup_library(mixsup_runtime ROOM runtime DEPS mixsup::runtime_pipeline mixsup::model)
add_library(mixsup::runtime ALIAS mixsup_runtime)

mixsup_executable(mixsup-runtime ROOM runtime
  SOURCES app/main.cpp
  DEPS mixsup::runtime_pipeline mixsup::kitti CLI11::CLI11)
install(TARGETS mixsup-runtime RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
