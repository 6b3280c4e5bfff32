// The build is what the preset says it is: the binary's architecture (so the aarch64 suite
// really ran under qemu) and the sanitizers compiled in.

#include <iostream>
#include <string>
#include <string_view>
#include <sys/utsname.h>

#include <gtest/gtest.h>

namespace {

constexpr std::string_view compiled_arch() {
#if defined(__aarch64__)
  return "aarch64";
#elif defined(__x86_64__)
  return "x86_64";
#else
  return "other";
#endif
}

TEST(BuildConfigTest, BinaryArchitectureMatchesTheTarget) {
  utsname uts{};
  ASSERT_EQ(uname(&uts), 0);
  std::cout << "compiled for " << compiled_arch() << ", running on " << uts.machine << '\n';
  EXPECT_EQ(compiled_arch(), MIXSUP_EXPECTED_ARCH);
  // User-mode qemu reports the emulated machine, so this holds under emulation too.
  EXPECT_EQ(std::string_view(uts.machine), MIXSUP_EXPECTED_ARCH);
}

TEST(BuildConfigTest, SanitizersMatchTheConfiguration) {
  const std::string wanted = MIXSUP_EXPECTED_SANITIZERS;
#if defined(__SANITIZE_ADDRESS__)
  constexpr bool asan = true;
#else
  constexpr bool asan = false;
#endif
#if defined(__SANITIZE_THREAD__)
  constexpr bool tsan = true;
#else
  constexpr bool tsan = false;
#endif
  EXPECT_EQ(asan, wanted.find("address") != std::string::npos);
  EXPECT_EQ(tsan, wanted.find("thread") != std::string::npos);
}

}  // namespace
