mixsup_library(mixsup_geometry ROOM models
  SOURCES
    src/box.cpp
    src/footprint.cpp
    src/iou.cpp
    src/nms.cpp
    src/points_in_box.cpp)
add_library(mixsup::geometry ALIAS mixsup_geometry)
