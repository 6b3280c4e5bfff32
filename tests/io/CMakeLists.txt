mixsup_test(dataset_test
  SOURCES dataset/frame_test.cpp
  DEPS mixsup::dataset
  LABELS io)

# Reads the real KITTI frames in the shared folder (read-only) and writes into a fresh folder
# under the system temp directory.
mixsup_test(kitti_test
  SOURCES
    kitti/calib_test.cpp
    kitti/dataset_test.cpp
    kitti/difficulty_test.cpp
    kitti/image_test.cpp
    kitti/label_test.cpp
    kitti/malformed_test.cpp
    kitti/real_frames_test.cpp
    kitti/velodyne_test.cpp
  DEPS mixsup::kitti
  LABELS io)
target_compile_definitions(kitti_test PRIVATE
  MIXSUP_KITTI_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/kitti")
target_include_directories(kitti_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/kitti)
add_subdirectory(weights)

mixsup_test(model_test
  SOURCES
    model/config_json_test.cpp
    model/shipped_weights_test.cpp
  DEPS mixsup::model mixsup::detectors mixsup::test_golden
  LABELS io)
target_compile_definitions(model_test PRIVATE
  MIXSUP_SHIPPED_WEIGHTS="${PROJECT_SOURCE_DIR}/runtime/node/weights/centerpoint_pillar_mixsup.mixsupw")
if(CycloneDDS_FOUND)
  add_subdirectory(dds)
endif()
