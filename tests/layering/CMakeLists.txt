# Proves that the folder rules hold: forbidden includes fail to compile and forbidden
# dependencies fail to configure, while the allowed ones build. Fixture libraries stand in for
# the rooms so the checks do not depend on what the real rooms hold today.

set(_fx ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
mixsup_library(layering_fixture_models ROOM models INCLUDE_DIR ${_fx}/models)
mixsup_library(layering_fixture_io ROOM io INCLUDE_DIR ${_fx}/io DEPS layering_fixture_models)
mixsup_library(layering_fixture_runtime ROOM runtime INCLUDE_DIR ${_fx}/runtime
               DEPS layering_fixture_io)
mixsup_library(layering_fixture_offline ROOM offline INCLUDE_DIR ${_fx}/offline
               DEPS layering_fixture_io)

# Positive controls, built with everything else.
mixsup_library(layering_ok_runtime ROOM runtime SOURCES probes/runtime_uses_io_and_models.cpp
               DEPS layering_fixture_runtime)
mixsup_library(layering_ok_offline ROOM offline SOURCES probes/offline_uses_io_and_models.cpp
               DEPS layering_fixture_offline)

# Each forbidden include links only what its room may use; building it must fail for want of
# the header, which ctest checks in the compiler's message.
set(_fixture_of_models layering_fixture_models)
set(_fixture_of_io layering_fixture_io)
set(_fixture_of_runtime layering_fixture_runtime)
set(_fixture_of_offline layering_fixture_offline)
foreach(pair models:io io:runtime models:runtime runtime:offline offline:runtime io:offline)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 from)
  list(GET pair 1 to)
  set(probe layering_bad_${from}_includes_${to})
  mixsup_library(${probe} ROOM ${from} SOURCES probes/${from}_includes_${to}.cpp
                 DEPS ${_fixture_of_${from}} EXCLUDE_FROM_ALL)
  add_test(NAME layering.include.${from}_may_not_include_${to}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${probe})
  set_tests_properties(layering.include.${from}_may_not_include_${to} PROPERTIES
    PASS_REGULAR_EXPRESSION "mixsup_fixture/${to}_probe.hpp: No such file or directory"
    RESOURCE_LOCK build_tree LABELS layering)
endforeach()

# Dependency rules at configure time, in a throw-away project that uses the same functions.
set(_rules ${CMAKE_CURRENT_SOURCE_DIR}/rules_project)
function(layering_rule_test name expect)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/rules/${name})
  add_test(NAME layering.rule.${name}
           COMMAND ${CMAKE_COMMAND} -E env --unset=CXXFLAGS
                   ${CMAKE_COMMAND} -S ${_rules} -B ${dir} -G Ninja
                   -DMIXSUP_TOOLCHAIN_DIR=${PROJECT_SOURCE_DIR}/toolchain ${ARGN})
  set_tests_properties(layering.rule.${name} PROPERTIES
    PASS_REGULAR_EXPRESSION "${expect}" LABELS layering)
endfunction()
layering_rule_test(models_may_not_depend_on_io "may not depend on" -DFROM=models -DTO=io)
layering_rule_test(io_may_not_depend_on_runtime "may not depend on" -DFROM=io -DTO=runtime)
layering_rule_test(runtime_may_not_depend_on_offline "may not depend on"
                   -DFROM=runtime -DTO=offline)
layering_rule_test(offline_may_not_depend_on_runtime "may not depend on"
                   -DFROM=offline -DTO=runtime)
layering_rule_test(models_may_not_link_outside_eigen "may use only" -DFROM=models -DTO=external)
layering_rule_test(runtime_may_depend_on_io "Configuring done" -DFROM=runtime -DTO=io)
layering_rule_test(offline_may_depend_on_models "Configuring done" -DFROM=offline -DTO=models)
