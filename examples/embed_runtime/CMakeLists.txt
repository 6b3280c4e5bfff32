# A program outside the mixsup build that embeds its runtime: it finds an installed mixsup with
# find_package and links mixsup::runtime. Configure with -DCMAKE_PREFIX_PATH=<install prefix>.
cmake_minimum_required(VERSION 3.25)
project(embed_runtime LANGUAGES CXX)

find_package(mixsup 0.1 REQUIRED)

add_executable(embed_runtime main.cpp)
target_compile_features(embed_runtime PRIVATE cxx_std_20)
target_link_libraries(embed_runtime PRIVATE mixsup::runtime)
