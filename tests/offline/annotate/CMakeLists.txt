# offline/annotate: the server in process (gtest), and the page in a headless browser.
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()
mixsup_test(annotate_test
  SOURCES server_test.cpp
  DEPS mixsup::annotate mixsup::kitti mixsup::labels mixsup::sim PkgConfig::CPP_HTTPLIB
       nlohmann_json::nlohmann_json
  LABELS offline)

add_subdirectory(browser)
