mixsup_library(mixsup_dataset ROOM io SOURCES src/frame.cpp src/difficulty.cpp
               DEPS mixsup::geometry Eigen3::Eigen)
add_library(mixsup::dataset ALIAS mixsup_dataset)
