# offline/annotate: the server in process (gtest), and the page in a headless browser.
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 REQUIRED)
endif()
mixsup_test(annotate_test
  SOURCES server_test.cpp
  DEPS mixsup::annotate mixsup::eval mixsup::kitti mixsup::labels mixsup::sim PkgConfig::CPP_HTTPLIB
       nlohmann_json::nlohmann_json
  LABELS offline)

# The tool's side: help, clear refusals, and the cost report of a set without timings.
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)
function(annotate_cli_test name regex)
  add_test(NAME annotate.cli_${name} COMMAND mixsup ${ARGN})
  set_tests_properties(annotate.cli_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}"
                       LABELS offline)
endfunction()
annotate_cli_test(help "--data.*--out.*--labels.*--suggest.*--port.*--bind.*--box-share" annotate
                  --help)
annotate_cli_test(missing_data "--data: Directory does not exist" annotate --data
                  ${_work}/no-such-dir --out ${_work}/x.json)
annotate_cli_test(stats_needs_input "a data set folder or --labels" stats)
file(MAKE_DIRECTORY ${_work})
file(WRITE ${_work}/untimed.json [=[{
  "format": "mixsup-label-set",
  "version": 1,
  "dataset": "d",
  "config": {"mode":"box_share","share":0.5,"boost":{},"noise":0,"click_margin":0.1,"click_sigma":0.05,"seed":7},
  "summary": {"frames":1,"objects":2,"boxes":1,"clusters":1,"dropped":0,"cost":0.57},
  "frames": [
    {"id":"000000","objects":2,"skipped_empty":0,"dropped":[],"boxes":[{"object":1,"class":"Car","box":[6.0,0.0,-1.0,1.0,0.8,1.5,0.3]}],"clusters":[{"object":0,"class":"Car","centre":[0.0,0.0,-1.0],"radius":0.5,"points":[0,1,2],"seconds":2.5}]}
  ]
}
]=])
annotate_cli_test(stats_untimed
                  "\\| cluster \\| 1 \\| 2.50 .*no measured ratio.*paper's is 0.14.*cost in box units: 1.14.*annotation cost.*0.570"
                  stats --labels ${_work}/untimed.json)

add_subdirectory(browser)
