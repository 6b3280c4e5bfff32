# offline/autolabel: mask files, the lift, SAR, automatic label sets; with the panoptic quality of
# offline/eval and the simulated camera's mask faults of offline/sim that feed and score them.
mixsup_test(autolabel_test
  SOURCES
    auto_labels_test.cpp
    lift_test.cpp
    mask_faults_test.cpp
    masks_test.cpp
    panoptic_test.cpp
    sar_test.cpp
  DEPS mixsup::autolabel mixsup::eval mixsup::labels mixsup::sim
  LABELS offline)
