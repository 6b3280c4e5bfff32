# offline/train/assign: MixSup assignment, losses (finite differences) and augmentation.
mixsup_test(train_assign_test
  SOURCES
    anchor_assign_test.cpp
    anchor_loss_test.cpp
    assign_test.cpp
    augment_test.cpp
    gt_database_test.cpp
    loss_test.cpp
    object_noise_test.cpp
    proposal_assign_test.cpp
    sensor_augment_test.cpp
  DEPS mixsup::train_assign mixsup::labels mixsup::geometry mixsup::dataset
  LABELS offline)
