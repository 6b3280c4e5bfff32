#include "mixsup/train/init.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "mixsup/train/error.hpp"

namespace mixsup::train {
namespace {

void check(std::size_t fan_in, double gain, const char* who) {
  if (fan_in == 0 || !(gain > 0.0)) {
    throw TrainError(std::string(who) + ": needs fan_in > 0 and gain > 0 (fan_in " +
                     std::to_string(fan_in) + ", gain " + std::to_string(gain) + ")");
  }
}

}  // namespace

SeededRandom::SeededRandom(std::uint64_t seed) noexcept : engine_(seed) {}

double SeededRandom::uniform() noexcept {
  // The top 53 bits fill a double's mantissa exactly: [0, 1) with no rounding to 1.
  return static_cast<double>(engine_() >> 11U) * 0x1.0p-53;
}

double SeededRandom::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]: log stays finite
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

void kaiming_normal(std::span<float> weights, std::size_t fan_in, std::uint64_t seed, double gain) {
  check(fan_in, gain, "kaiming_normal");
  const double stddev = gain / std::sqrt(static_cast<double>(fan_in));
  SeededRandom rng(seed);
  for (float& w : weights) {
    w = static_cast<float>(stddev * rng.normal());
  }
}

void kaiming_uniform(std::span<float> weights, std::size_t fan_in, std::uint64_t seed,
                     double gain) {
  check(fan_in, gain, "kaiming_uniform");
  const double bound = gain * std::sqrt(3.0 / static_cast<double>(fan_in));
  SeededRandom rng(seed);
  for (float& w : weights) {
    w = static_cast<float>(bound * (2.0 * rng.uniform() - 1.0));
  }
}

void constant_init(std::span<float> values, float value) noexcept {
  for (float& v : values) {
    v = value;
  }
}

float prior_bias(double probability) {
  if (!(probability > 0.0 && probability < 1.0)) {
    throw TrainError("prior_bias: probability must be in (0, 1), got " +
                     std::to_string(probability));
  }
  return static_cast<float>(-std::log((1.0 - probability) / probability));
}

}  // namespace mixsup::train
