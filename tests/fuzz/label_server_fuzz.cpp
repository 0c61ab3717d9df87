// libFuzzer target: rlsf::fuzz::LabelServerTarget (tests/fuzz/label_server_target.h says what it
// sends).
#include "tests/fuzz/label_server_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rlsf::fuzz::LabelServerTarget(data, size);
  return 0;
}
