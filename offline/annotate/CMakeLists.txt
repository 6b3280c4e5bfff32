# The browser annotator behind `mixsup annotate` (README.md): a session over a data set's frames
# and its label-set file, and the HTTP server of the embedded page (cpp-httplib from Debian).
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(_assets ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp)
add_custom_command(OUTPUT ${_assets}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_assets} -DHTML=${_web}/index.html -DJS=${_web}/app.js
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${_web}/index.html ${_web}/app.js ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the annotator's page")

mixsup_library(mixsup_annotate ROOM offline
  SOURCES
    src/atomic_file.cpp
    src/ground.cpp
    src/server.cpp
    src/session.cpp
    ${_assets}
  DEPS mixsup::labels mixsup::dataset mixsup::geometry
  PRIVATE_DEPS mixsup::kitti mixsup::eval nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB)
target_include_directories(mixsup_annotate PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The generated file stands alone: keeping it out of the unity sources keeps its huge literals
# out of the other files' compile.
set_source_files_properties(${_assets} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_library(mixsup::annotate ALIAS mixsup_annotate)
