#pragma once
// One self-overwriting progress line on stderr for long work: "label: 120/400 (30 %), 41.2/s,
// ETA 7 s". Quiet when stderr is not a terminal, except for the final line.

#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace mixsup::cli {

class Progress {
 public:
  Progress(std::string label, std::size_t total)
      : label_(std::move(label)), total_(total), tty_(isatty(STDERR_FILENO) != 0) {}

  void update(std::size_t done) {
    const double s = seconds();
    if (!tty_ || (s - last_ < 0.2 && done < total_)) {
      return;
    }
    last_ = s;
    print(done, s, "\r");
  }

  void finish() { print(total_, seconds(), tty_ ? "\r" : ""), std::fputc('\n', stderr); }

 private:
  [[nodiscard]] double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void print(std::size_t done, double s, const char* prefix) const {
    const double rate = s > 0.0 ? static_cast<double>(done) / s : 0.0;
    const double eta = rate > 0.0 ? static_cast<double>(total_ - done) / rate : 0.0;
    std::fprintf(
        stderr, "%s%s: %zu/%zu (%.0f %%), %.1f/s, ETA %.0f s   ", prefix, label_.c_str(), done,
        total_,
        total_ > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0, rate,
        eta);
  }

  std::string label_;
  std::size_t total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = -1.0;
};

}  // namespace mixsup::cli
