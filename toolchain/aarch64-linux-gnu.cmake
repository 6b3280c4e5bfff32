# Cross build for 64-bit Arm Linux with Debian's cross g++ and multiarch (:arm64) packages.
# Tests run under user-mode qemu, so ctest and gtest_discover_tests work unchanged.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Debian multiarch: :arm64 libraries and their CMake configs live under
# /usr/lib/aarch64-linux-gnu; the cross runtime (libc, libstdc++) under /usr/aarch64-linux-gnu.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /usr)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# Name the target CPU explicitly (docs/design.md, "Facts the design rests on": portable and cross builds say what they target).
# armv8.2-a covers Cortex-A76/A78AE and Neoverse N1, the usual in-vehicle application cores.
set(MIXSUP_AARCH64_ARCH "armv8.2-a" CACHE STRING "-march for the aarch64 cross build")
set(CMAKE_C_FLAGS_INIT "-march=${MIXSUP_AARCH64_ARCH}")
set(CMAKE_CXX_FLAGS_INIT "-march=${MIXSUP_AARCH64_ARCH}")

find_program(MIXSUP_QEMU_AARCH64 qemu-aarch64 REQUIRED)
# A CPU model that implements armv8.2-a; -L points qemu's loader at the cross sysroot.
set(CMAKE_CROSSCOMPILING_EMULATOR "${MIXSUP_QEMU_AARCH64};-cpu;max;-L;/usr/aarch64-linux-gnu")
