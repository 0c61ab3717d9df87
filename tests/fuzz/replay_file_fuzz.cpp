// libFuzzer target: rlsf::fuzz::ReplayFileTarget (tests/fuzz/targets.h says what it reads).
#include "tests/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rlsf::fuzz::ReplayFileTarget(data, size);
  return 0;
}
