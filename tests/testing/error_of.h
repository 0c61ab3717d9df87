#pragma once
// The message of the rlsf::InputError a call throws, "" when it throws none: how tests check that
// bad input is refused with a message naming what is wrong.

#include <functional>
#include <string>

#include "core/error.h"

namespace rlsf::testing {

inline std::string ErrorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace rlsf::testing
