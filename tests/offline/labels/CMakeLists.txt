mixsup_test(labels_test
  SOURCES
    budget_test.cpp
    cluster_test.cpp
    cost_test.cpp
    label_set_file_test.cpp
    label_seconds_test.cpp
    noise_test.cpp
    pseudo_boxes_test.cpp
    three_click_test.cpp
  DEPS mixsup::labels
  LABELS offline)
