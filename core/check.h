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

// Turns the streamed expression into void so that the macro is one expression (no dangling else):
// operator& binds more loosely than <<, so the whole message is streamed first.
struct Voidify {
  void operator&(std::ostream&) {}
};

}  // namespace rlsf::internal

// RLSF_CHECK(n > 0) << "n = " << n;
#define RLSF_CHECK(condition)                 \
  (condition) ? static_cast<void>(0)          \
              : ::rlsf::internal::Voidify() & \
                    ::rlsf::internal::CheckFailure(__FILE__, __LINE__, #condition).stream()
