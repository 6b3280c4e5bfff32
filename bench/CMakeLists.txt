# Google Benchmark programs. Each prints Google Benchmark's own output, then one table of
# medians over repetitions; `bench/run` builds the release-native preset and runs them all.
mixsup_library(mixsup_bench_table ROOM bench SOURCES table/table_reporter.cpp
               INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/table/include DEPS benchmark::benchmark)

mixsup_executable(geometry_bench ROOM bench SOURCES geometry_bench.cpp
                  DEPS mixsup::geometry mixsup_bench_table)
mixsup_executable(conv_bench ROOM bench SOURCES conv_bench.cpp
                  DEPS mixsup::nn Eigen3::Eigen mixsup_bench_table)
mixsup_executable(sim_bench ROOM bench SOURCES sim_bench.cpp
                  DEPS mixsup::sim mixsup_bench_table)
mixsup_executable(autolabel_bench ROOM bench SOURCES autolabel_bench.cpp
                  DEPS mixsup::autolabel mixsup::sim mixsup_bench_table)
mixsup_executable(detector_bench ROOM bench SOURCES detector_bench.cpp
                  DEPS mixsup::detectors mixsup::sim mixsup_bench_table)
mixsup_executable(anchor_bench ROOM bench SOURCES anchor_bench.cpp
                  DEPS mixsup::detectors mixsup::sim mixsup::labels mixsup::train_assign
                       mixsup_bench_table)
mixsup_executable(refine_bench ROOM bench SOURCES refine_bench.cpp
                  DEPS mixsup::detectors mixsup::sim mixsup_bench_table)
mixsup_executable(ring_bench ROOM bench SOURCES ring_bench.cpp
                  DEPS mixsup::runtime_concurrency mixsup_bench_table)
mixsup_executable(handoff_bench ROOM bench SOURCES handoff_bench.cpp
                  DEPS mixsup::runtime_concurrency mixsup_bench_table)
mixsup_executable(runtime_bench ROOM bench SOURCES runtime_bench.cpp
                  DEPS mixsup::runtime_pipeline mixsup::sim mixsup_bench_table)
if(TARGET mixsup::dds)
  mixsup_executable(dds_latency_bench ROOM bench SOURCES dds_latency_bench.cpp
                    DEPS mixsup::dds mixsup_bench_table)
  target_compile_definitions(dds_latency_bench PRIVATE MIXSUP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# The PyTorch peer's mixsup side (bench/torch_peer/README.md): dumps the network's inputs and
# outputs for torch_peer.py and times the network alone.
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()
mixsup_executable(torch_peer_io ROOM bench SOURCES torch_peer/dump_and_time.cpp
                  DEPS mixsup::detectors mixsup::model mixsup::sim CLI11::CLI11
                       nlohmann_json::nlohmann_json)
