mixsup_test(toolchain_test SOURCES build_config_test.cpp LABELS toolchain)
list(JOIN MIXSUP_SANITIZE "," _sanitizers)
target_compile_definitions(toolchain_test PRIVATE
  MIXSUP_EXPECTED_ARCH="${CMAKE_SYSTEM_PROCESSOR}"
  MIXSUP_EXPECTED_SANITIZERS="${_sanitizers}")

# Documents name only paths, presets and targets that exist (toolchain/check-docs), and the
# checker catches planted mistakes in a fixture.
find_program(MIXSUP_PYTHON3 python3)
if(MIXSUP_PYTHON3)
  add_test(NAME docs.names_exist
           COMMAND ${MIXSUP_PYTHON3} ${PROJECT_SOURCE_DIR}/toolchain/check-docs
                   --root ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.names_exist PROPERTIES LABELS "toolchain;docs")
  add_test(NAME docs.catches_planted_names
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_catches.sh)
  set_tests_properties(docs.catches_planted_names PROPERTIES LABELS "toolchain;docs")
else()
  message(STATUS "python3 not found: the docs.* tests are not registered")
endif()
