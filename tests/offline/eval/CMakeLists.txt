mixsup_test(eval_test
  SOURCES
    average_precision_test.cpp
    evaluate_test.cpp
    report_test.cpp
    result_files_test.cpp
  DEPS mixsup::eval mixsup::kitti mixsup::geometry
  LABELS offline)

# Not a ctest: run.py compares it with a literal port of the devkit (devkit_crosscheck/).
mixsup_executable(eval_devkit_crosscheck ROOM tests
  SOURCES devkit_crosscheck/main.cpp
  DEPS mixsup::eval)
