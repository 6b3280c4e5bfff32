#pragma once

#include <stdexcept>

namespace mixsup::train {

// A sample, label or configuration that the assignment, losses or augmentation cannot use
// (mismatched frame, point id out of range, bad map size, bad box). Offline code: it throws,
// with the offending value in the message.
class AssignError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mixsup::train
