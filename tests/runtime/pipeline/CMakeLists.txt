# The pipeline (runtime/pipeline): parity with detectors::Inference, hostile frames, the plan,
# the worker thread; and, in a binary of its own (interposed allocator and pthread), the
# zero-allocation / zero-mutex proof on the worker thread. Weights files come from the offline
# exporter (tests may link offline code; the runtime library does not).
mixsup_test(runtime_pipeline_test
  SOURCES anchor_pipeline_test.cpp pipeline_test.cpp translation_invariant_test.cpp
          two_stage_pipeline_test.cpp
  DEPS mixsup::runtime_pipeline mixsup::train_graph mixsup::model mixsup::test_threads
  LABELS runtime)

mixsup_test(runtime_pipeline_hot_path_test
  SOURCES pipeline_hot_path_test.cpp
  DEPS mixsup::runtime_pipeline mixsup::train_graph mixsup::model mixsup::test_threads
       mixsup::alloc_counter mixsup::mutex_counter
  LABELS runtime)

# The program: a missing or corrupt weights file is a clear message and exit status 1.
add_test(NAME RuntimeProgram.MissingWeights
         COMMAND mixsup-runtime --weights ${CMAKE_CURRENT_BINARY_DIR}/no-such.mxw --print-plan)
set_tests_properties(RuntimeProgram.MissingWeights PROPERTIES
  LABELS runtime WILL_FAIL TRUE)
add_test(NAME RuntimeProgram.MissingWeightsMessage
         COMMAND mixsup-runtime --weights ${CMAKE_CURRENT_BINARY_DIR}/no-such.mxw)
set_tests_properties(RuntimeProgram.MissingWeightsMessage PROPERTIES
  LABELS runtime PASS_REGULAR_EXPRESSION "cannot load weights: .*no-such.mxw")
add_test(NAME RuntimeProgram.Help COMMAND mixsup-runtime --help)
set_tests_properties(RuntimeProgram.Help PROPERTIES
  LABELS runtime PASS_REGULAR_EXPRESSION "--print-plan")

# The program on a real file: --print-plan, and --bench-frames over a small data set (that one
# starts the worker thread, which qemu-user cannot, so emulated builds skip it).
mixsup_executable(runtime_pipeline_make_fixture ROOM tests SOURCES make_fixture.cpp
  DEPS mixsup::train_graph mixsup::model mixsup::kitti mixsup::detectors mixsup::sim)
set(_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/program-fixture)
add_test(NAME RuntimeProgram.MakeFixture
         COMMAND runtime_pipeline_make_fixture ${_fixture_dir})
set_tests_properties(RuntimeProgram.MakeFixture PROPERTIES
  LABELS runtime FIXTURES_SETUP runtime_program)
add_test(NAME RuntimeProgram.PrintPlan
         COMMAND mixsup-runtime --weights ${_fixture_dir}/model.mxw --print-plan)
set_tests_properties(RuntimeProgram.PrintPlan PROPERTIES
  LABELS runtime FIXTURES_REQUIRED runtime_program
  PASS_REGULAR_EXPRESSION "graph.workspace.*total.*memory-mapped weights file.*activation")
if(NOT CMAKE_CROSSCOMPILING_EMULATOR)
  add_test(NAME RuntimeProgram.BenchFrames
           COMMAND mixsup-runtime --weights ${_fixture_dir}/model.mxw --bench-frames 20
                   --data ${_fixture_dir}/data)
  set_tests_properties(RuntimeProgram.BenchFrames PROPERTIES
    LABELS runtime FIXTURES_REQUIRED runtime_program
    PASS_REGULAR_EXPRESSION "20 frames \\(3 distinct.*processed +20 frames.*end_to_end +20 ")
endif()

# Every driver point layout (Autoware, Velodyne, Ouster, PCL) read by the node's reader code
# gives the float layout's detections (needs the DDS layer, so only where Cyclone is found).
if(TARGET mixsup::dds)
  mixsup_test(runtime_driver_layouts_test
    SOURCES driver_layouts_detect_test.cpp
    DEPS mixsup::dds mixsup::detectors mixsup::train_graph mixsup::model
    LABELS runtime)
  target_include_directories(runtime_driver_layouts_test PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/io/dds)
endif()
