mixsup_test(toolchain_test SOURCES build_config_test.cpp LABELS toolchain)
target_compile_definitions(toolchain_test PRIVATE
  MIXSUP_EXPECTED_ARCH="${CMAKE_SYSTEM_PROCESSOR}"
  MIXSUP_EXPECTED_SANITIZERS="${MIXSUP_SANITIZE}")
