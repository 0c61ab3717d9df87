#pragma once
// Always-on checks for programming errors: on failure, print file, line, the condition and an
// optional streamed message, then abort. Bad user input is not a programming error: throw
// rlsf::InputError (core/error.h) instead.

#include <sstream>

namespace rlsf::internal {

class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition);
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;
  [[noreturn]] ~CheckFailure();
  std::ostringstream& stream() { return message_; }

 private:
  const char* file_;
  int line_;
  const char* condition_;
  std::ostringstream message_;
};

}  // namespace rlsf::internal

// RLSF_CHECK(n > 0) << "n = " << n;
#define RLSF_CHECK(condition) \
  if (condition) {            \
  } else                      \
    ::rlsf::internal::CheckFailure(__FILE__, __LINE__, #condition).stream()
