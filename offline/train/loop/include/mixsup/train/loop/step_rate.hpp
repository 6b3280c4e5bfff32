#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace mixsup::train {

// The training speed over the last few progress intervals rather than since the process began:
// after a stall (another job on the host, a suspended laptop) the average since the start reads
// low for hours, and an ETA drawn from it is wrong for as long.
class StepRate {
 public:
  static constexpr std::size_t kWindow = 8;  // progress intervals the rate is taken over

  // Records that `steps` steps were done by `seconds` (both since any common origin, rising).
  void mark(double seconds, std::int64_t steps) {
    marks_[next_] = {seconds, steps};
    next_ = (next_ + 1) % marks_.size();
    count_ = count_ < marks_.size() ? count_ + 1 : count_;
  }

  // Steps per second between the oldest and the newest mark of the window; 0 before two marks.
  [[nodiscard]] double steps_per_s() const {
    if (count_ < 2) {
      return 0.0;
    }
    const Mark& newest = marks_[(next_ + marks_.size() - 1) % marks_.size()];
    const Mark& oldest = marks_[(next_ + marks_.size() - count_) % marks_.size()];
    const double seconds = newest.seconds - oldest.seconds;
    return seconds > 0.0 ? static_cast<double>(newest.steps - oldest.steps) / seconds : 0.0;
  }

 private:
  struct Mark {
    double seconds = 0.0;
    std::int64_t steps = 0;
  };
  std::array<Mark, kWindow + 1> marks_{};
  std::size_t next_ = 0;
  std::size_t count_ = 0;
};

}  // namespace mixsup::train
