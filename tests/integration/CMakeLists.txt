# Processes talking over loopback DDS (issue 7): the node, replay and listen, started and
# stopped by bash scripts. Not under the cross-compiling emulator (threads hang there) and only
# where Cyclone DDS was found.
if(CMAKE_CROSSCOMPILING OR NOT TARGET mixsup-node)
  return()
endif()

set(_weights ${PROJECT_SOURCE_DIR}/runtime/node/weights/centerpoint_pillar_mixsup.mixsupw)
set(_cyclone file://${PROJECT_SOURCE_DIR}/runtime/node/config/cyclonedds-loopback.xml)
# Ten domain ids in a row per build tree, the block picked by a hash of the build folder: two
# build trees testing at once on one host (a developer beside CI, two presets) rarely share one.
# Blocks avoid 0 (ROS 2's default) and 100-199 (the loopback tests pick theirs by pid there).
string(SHA1 _tree_hash "${PROJECT_BINARY_DIR}")
string(SUBSTRING "${_tree_hash}" 0 6 _tree_hash)
math(EXPR _block "0x${_tree_hash} % 12")
if(_block LESS 9)
  math(EXPR _domain "10 + 10 * ${_block}")
else()
  math(EXPR _domain "200 + 10 * (${_block} - 9)")
endif()
# Sanitized builds run the network several times slower: there the rate test checks the
# accounting (received = published - counted drops) but not drops = 0.
set(_sanitized 0)
if(MIXSUP_SANITIZE)
  set(_sanitized 1)
endif()
foreach(t node_rate node_malformed node_restart node_bad_weights node_status node_layouts
          node_weights_rewrite node_stamp_deadline node_frames node_shm)
  add_test(NAME Integration.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
  set_tests_properties(Integration.${t} PROPERTIES
    ENVIRONMENT "MIXSUP=$<TARGET_FILE:mixsup>;NODE=$<TARGET_FILE:mixsup-node>;WEIGHTS=${_weights};CYCLONEDDS_URI=${_cyclone};WORK=${CMAKE_CURRENT_BINARY_DIR}/${t};DOMAIN=${_domain};SANITIZED=${_sanitized}"
    LABELS integration TIMEOUT 300)
  math(EXPR _domain "${_domain} + 1")
endforeach()
# The 10 Hz test measures drops under a steady rate: alone on the machine, not beside a build.
set_tests_properties(Integration.node_rate PROPERTIES RUN_SERIAL TRUE)
# Reads the host's UDP counter, and RouDi is one per host: alone. 77: iceoryx not installed.
set_tests_properties(Integration.node_shm PROPERTIES RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
