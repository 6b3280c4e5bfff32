#include "mixsup/train/optim.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "mixsup/train/error.hpp"

namespace mixsup::train {

Adam::Adam(std::vector<ParamRef> params, AdamConfig config)
    : params_(std::move(params)), config_(config) {
  if (!(config_.beta1 >= 0.0 && config_.beta1 < 1.0 && config_.beta2 >= 0.0 &&
        config_.beta2 < 1.0 && config_.epsilon > 0.0 && config_.weight_decay >= 0.0)) {
    throw TrainError("Adam: needs 0 <= beta1, beta2 < 1, epsilon > 0, weight_decay >= 0");
  }
  m_.reserve(params_.size());
  v_.reserve(params_.size());
  for (std::size_t i = 0; i < params_.size(); ++i) {
    if (params_[i].value.size() != params_[i].grad.size()) {
      throw TrainError("Adam: parameter " + std::to_string(i) + " has " +
                       std::to_string(params_[i].value.size()) + " values but " +
                       std::to_string(params_[i].grad.size()) + " gradients");
    }
    m_.emplace_back(params_[i].value.size(), 0.0);
    v_.emplace_back(params_[i].value.size(), 0.0);
  }
}

void Adam::restore(std::int64_t steps, std::vector<std::vector<double>> first,
                   std::vector<std::vector<double>> second) {
  if (steps < 0) {
    throw TrainError("Adam::restore: negative step count " + std::to_string(steps));
  }
  if (first.size() != params_.size() || second.size() != params_.size()) {
    throw TrainError("Adam::restore: state for " + std::to_string(first.size()) + " / " +
                     std::to_string(second.size()) + " parameters, the optimiser has " +
                     std::to_string(params_.size()));
  }
  for (std::size_t i = 0; i < params_.size(); ++i) {
    if (first[i].size() != params_[i].value.size() || second[i].size() != params_[i].value.size()) {
      throw TrainError("Adam::restore: moments of parameter " + std::to_string(i) + " have " +
                       std::to_string(first[i].size()) + " / " + std::to_string(second[i].size()) +
                       " values, the parameter " + std::to_string(params_[i].value.size()));
    }
  }
  steps_ = steps;
  m_ = std::move(first);
  v_ = std::move(second);
}

void Adam::step(double lr) {
  if (!(lr >= 0.0)) {
    throw TrainError("Adam::step: learning rate must be >= 0, got " + std::to_string(lr));
  }
  ++steps_;
  const double b1 = config_.beta1;
  const double b2 = config_.beta2;
  const double t = static_cast<double>(steps_);
  const double correction1 = 1.0 - std::pow(b1, t);
  const double correction2 = 1.0 - std::pow(b2, t);
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const ParamRef& p = params_[i];
    const double wd = p.decay ? config_.weight_decay : 0.0;
    std::vector<double>& m = m_[i];
    std::vector<double>& v = v_[i];
    for (std::size_t j = 0; j < p.value.size(); ++j) {
      double value = p.value[j];
      double g = p.grad[j];
      if (config_.decoupled) {
        value -= lr * wd * value;
      } else {
        g += wd * value;
      }
      m[j] = b1 * m[j] + (1.0 - b1) * g;
      v[j] = b2 * v[j] + (1.0 - b2) * g * g;
      const double m_hat = m[j] / correction1;
      const double v_hat = v[j] / correction2;
      value -= lr * m_hat / (std::sqrt(v_hat) + config_.epsilon);
      p.value[j] = static_cast<float>(value);
    }
  }
}

OneCycle::OneCycle(OneCycleConfig config) : config_(config) {
  if (config_.total_steps < 2 || !(config_.max_lr > 0.0) ||
      !(config_.pct_start > 0.0 && config_.pct_start < 1.0) || !(config_.div_factor >= 1.0) ||
      !(config_.final_div_factor >= 1.0)) {
    throw TrainError(
        "OneCycle: needs total_steps >= 2, max_lr > 0, 0 < pct_start < 1 and "
        "div factors >= 1 (total_steps " +
        std::to_string(config_.total_steps) + ", pct_start " + std::to_string(config_.pct_start) +
        ")");
  }
  warmup_end_ = config_.pct_start * static_cast<double>(config_.total_steps - 1);
}

double OneCycle::lr(std::int64_t step) const noexcept {
  const double lr0 = config_.max_lr / config_.div_factor;
  const double lr_end = lr0 / config_.final_div_factor;
  const double last = static_cast<double>(config_.total_steps - 1);
  const double t = std::clamp(static_cast<double>(step), 0.0, last);
  const auto cosine = [](double from, double to, double fraction) {
    return from + (to - from) * (1.0 - std::cos(std::numbers::pi * fraction)) / 2.0;
  };
  if (t <= warmup_end_) {
    return cosine(lr0, config_.max_lr, t / warmup_end_);
  }
  return cosine(config_.max_lr, lr_end, (t - warmup_end_) / (last - warmup_end_));
}

double global_grad_norm(std::span<const std::span<const float>> grads) noexcept {
  double sum = 0.0;
  for (const std::span<const float> g : grads) {
    for (const float x : g) {
      sum += static_cast<double>(x) * x;
    }
  }
  return std::sqrt(sum);
}

double clip_grad_norm(std::span<const std::span<float>> grads, double max_norm) {
  if (!(max_norm > 0.0)) {
    throw TrainError("clip_grad_norm: max_norm must be > 0, got " + std::to_string(max_norm));
  }
  double sum = 0.0;
  for (const std::span<float> g : grads) {
    for (const float x : g) {
      sum += static_cast<double>(x) * x;
    }
  }
  const double norm = std::sqrt(sum);
  if (norm > max_norm) {
    const double scale = max_norm / norm;
    for (const std::span<float> g : grads) {
      for (float& x : g) {
        x = static_cast<float>(x * scale);
      }
    }
  }
  return norm;
}

}  // namespace mixsup::train
