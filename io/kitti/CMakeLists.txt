mixsup_library(mixsup_kitti ROOM io
  SOURCES
    src/calib.cpp
    src/dataset.cpp
    src/difficulty.cpp
    src/format_error.cpp
    src/image.cpp
    src/label.cpp
    src/text.cpp
    src/velodyne.cpp
  DEPS mixsup::dataset mixsup::geometry Eigen3::Eigen)
add_library(mixsup::kitti ALIAS mixsup_kitti)
