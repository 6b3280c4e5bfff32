#pragma once

#include <stdexcept>

namespace mixsup::train {

// A tensor or parameter whose shape does not fit the layer, or a setting out of its domain.
// Training is offline, so mistakes throw with the offending values in the message.
class TrainError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mixsup::train
