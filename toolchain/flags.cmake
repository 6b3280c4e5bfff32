# Warning, sanitizer and tuning flags for mixsup's own targets (never for third-party code).

option(MIXSUP_WERROR "Treat warnings as errors" OFF)
option(MIXSUP_NATIVE "Tune for this host's CPU (-march=native); off keeps binaries portable" OFF)
set(MIXSUP_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address;undefined' or 'thread'")

add_library(mixsup_flags INTERFACE)
add_library(mixsup::flags ALIAS mixsup_flags)
# In the export set because the static libraries name it ($<LINK_ONLY:...>): it carries no link
# options, so an installed consumer compiles with its own warnings.
set_target_properties(mixsup_flags PROPERTIES EXPORT_NAME flags)
install(TARGETS mixsup_flags EXPORT mixsupTargets)

target_compile_features(mixsup_flags INTERFACE cxx_std_20)
target_compile_options(mixsup_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wformat=2 -Wimplicit-fallthrough
  -Wmisleading-indentation -Wduplicated-cond -Wlogical-op)
# No silent fusing of a * b + c: g++ does it by default for aarch64 and for -march=native, which
# moves last bits and makes seeded data (sim frames, label sets) differ between builds.
# Kernels that want FMA say so explicitly (Eigen's packet math uses intrinsics).
target_compile_options(mixsup_flags INTERFACE -ffp-contract=off)
if(MIXSUP_WERROR)
  target_compile_options(mixsup_flags INTERFACE -Werror)
endif()

# GCC 12 at -O3 warns falsely about overlapping memcpy inside std::string concatenation
# (GCC bug 105329); -O2 builds keep the warning.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(mixsup_flags INTERFACE $<$<CONFIG:Release>:-Wno-restrict>)
endif()

if(MIXSUP_NATIVE)
  if(CMAKE_CROSSCOMPILING)
    message(FATAL_ERROR "MIXSUP_NATIVE makes no sense in a cross build: name the target CPU")
  endif()
  # GCC 12 warns falsely inside Eigen's AVX-512 intrinsics (GCC bug 105593).
  target_compile_options(mixsup_flags INTERFACE -march=native -Wno-maybe-uninitialized)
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
