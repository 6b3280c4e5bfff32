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

# The package installs and serves another project (examples/embed_runtime), through
# find_package(mixsup) and pkg-config. Native, unsanitised builds only: a sanitised install would
# need its consumer to link the sanitizer runtimes too.
find_program(MIXSUP_PKG_CONFIG pkg-config)
if(NOT CMAKE_CROSSCOMPILING AND NOT MIXSUP_SANITIZE AND MIXSUP_PKG_CONFIG)
  add_test(NAME install.embed_runtime COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_embed_runtime.sh)
  set_tests_properties(install.embed_runtime PROPERTIES
    ENVIRONMENT "BUILD=${PROJECT_BINARY_DIR};SRC=${PROJECT_SOURCE_DIR};WORK=${CMAKE_CURRENT_BINARY_DIR}/install_test;CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    LABELS "toolchain;install" RESOURCE_LOCK build_tree TIMEOUT 600)
elseif(NOT CMAKE_CROSSCOMPILING AND NOT MIXSUP_SANITIZE)
  message(WARNING "pkg-config not found (toolchain/install-deps installs it): install.embed_runtime is not registered")
endif()
