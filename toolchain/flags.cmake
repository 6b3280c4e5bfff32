# Warning, sanitizer and tuning flags for mixsup's own targets (never for third-party code).

option(MIXSUP_WERROR "Treat warnings as errors" OFF)
option(MIXSUP_NATIVE "Tune for this host's CPU (-march=native); off keeps binaries portable" OFF)
set(MIXSUP_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address;undefined' or 'thread'")

add_library(mixsup_flags INTERFACE)
add_library(mixsup::flags ALIAS mixsup_flags)

target_compile_features(mixsup_flags INTERFACE cxx_std_20)
target_compile_options(mixsup_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wformat=2 -Wimplicit-fallthrough
  -Wmisleading-indentation -Wduplicated-cond -Wlogical-op)
if(MIXSUP_WERROR)
  target_compile_options(mixsup_flags INTERFACE -Werror)
endif()

if(MIXSUP_NATIVE)
  if(CMAKE_CROSSCOMPILING)
    message(FATAL_ERROR "MIXSUP_NATIVE makes no sense in a cross build: name the target CPU")
  endif()
  target_compile_options(mixsup_flags INTERFACE -march=native)
endif()

if(MIXSUP_SANITIZE)
  list(JOIN MIXSUP_SANITIZE "," _mixsup_sanitizers)
  set(_mixsup_san_flags -fsanitize=${_mixsup_sanitizers} -fno-omit-frame-pointer)
  if("undefined" IN_LIST MIXSUP_SANITIZE)
    # An undefined-behaviour report must fail the test, not scroll past.
    list(APPEND _mixsup_san_flags -fno-sanitize-recover=all)
  endif()
  # Sanitize every target (gtest included) so instrumented and plain code never mix.
  add_compile_options(${_mixsup_san_flags})
  add_link_options(${_mixsup_san_flags})
endif()
