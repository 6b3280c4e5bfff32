# run(EXPECT ARGS...): runs mixsup (under the emulator where there is one) with ARGS and fails
# the script unless it exits 0 and its output matches EXPECT. Included by the -P scripts here.
function(run expect)
  execute_process(COMMAND ${EMULATOR} ${MIXSUP} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  message(STATUS "mixsup ${ARGN}\n${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "mixsup ${ARGN} exited ${rc}: ${err}")
  endif()
  if(NOT out MATCHES "${expect}")
    message(FATAL_ERROR "mixsup ${ARGN}: output does not match '${expect}'")
  endif()
endfunction()

# run_fails(EXPECT ARGS...): mixsup must exit non-zero and say EXPECT on stderr.
function(run_fails expect)
  execute_process(COMMAND ${EMULATOR} ${MIXSUP} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  message(STATUS "mixsup ${ARGN} (expected to fail)\n${err}")
  if(rc EQUAL 0)
    message(FATAL_ERROR "mixsup ${ARGN} exited 0; expected a failure saying '${expect}'")
  endif()
  if(NOT err MATCHES "${expect}")
    message(FATAL_ERROR "mixsup ${ARGN}: stderr does not match '${expect}': ${err}")
  endif()
endfunction()
