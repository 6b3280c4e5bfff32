mixsup_library(mixsup_render ROOM offline SOURCES src/bev.cpp src/png.cpp src/text.cpp
               DEPS mixsup::dataset mixsup::geometry)
add_library(mixsup::render ALIAS mixsup_render)
