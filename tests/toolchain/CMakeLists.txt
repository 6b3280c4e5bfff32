mixsup_test(toolchain_test SOURCES build_config_test.cpp LABELS toolchain)
list(JOIN MIXSUP_SANITIZE "," _sanitizers)
target_compile_definitions(toolchain_test PRIVATE
  MIXSUP_EXPECTED_ARCH="${CMAKE_SYSTEM_PROCESSOR}"
  MIXSUP_EXPECTED_SANITIZERS="${_sanitizers}")
