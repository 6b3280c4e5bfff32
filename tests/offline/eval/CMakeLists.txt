mixsup_test(eval_test
  SOURCES
    average_precision_test.cpp
    devkit_test.cpp
    evaluate_test.cpp
    heading_test.cpp
    operating_points_test.cpp
    report_test.cpp
    result_files_test.cpp
  DEPS mixsup::eval mixsup::kitti mixsup::geometry
  LABELS offline)
target_compile_definitions(eval_test PRIVATE
  MIXSUP_DEVKIT_CASES="${CMAKE_CURRENT_SOURCE_DIR}/devkit_oracle/cases"
  MIXSUP_KITTI_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/kitti")

# Not a ctest: run.py compares it with a literal port of the devkit (devkit_crosscheck/).
mixsup_executable(eval_devkit_crosscheck ROOM tests
  SOURCES devkit_crosscheck/main.cpp
  DEPS mixsup::eval)
