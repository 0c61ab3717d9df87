// libFuzzer target: rlsf::fuzz::ModelFileTarget (tests/fuzz/targets.h says what it reads).
#include "tests/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rlsf::fuzz::ModelFileTarget(data, size);
  return 0;
}
