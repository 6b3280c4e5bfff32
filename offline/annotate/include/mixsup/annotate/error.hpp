#pragma once
// Errors of the annotator. The server turns them into HTTP statuses; `mixsup annotate` into
// one line and a non-zero exit.

#include <stdexcept>
#include <string>

namespace mixsup::annotate {

class AnnotateError : public std::runtime_error {
 public:
  enum class Kind { bad_request, not_found };
  AnnotateError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  [[nodiscard]] Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

[[noreturn]] inline void bad_request(const std::string& what) {
  throw AnnotateError(AnnotateError::Kind::bad_request, what);
}
[[noreturn]] inline void not_found(const std::string& what) {
  throw AnnotateError(AnnotateError::Kind::not_found, what);
}

}  // namespace mixsup::annotate
