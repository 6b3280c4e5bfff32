#pragma once

#include <stdexcept>

namespace mixsup::labels {

// Bad configuration, a label set that does not fit its frames, or a malformed label-set file.
class LabelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mixsup::labels
