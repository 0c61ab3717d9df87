#pragma once
// Small helpers the benchmark programs share: medians and integer flags.

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace rlsf::bench {

inline double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// The integer after `name` on the command line, or `fallback`.
inline int IntFlag(int argc, char** argv, const char* name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return std::atoi(argv[i + 1]);
  }
  return fallback;
}

}  // namespace rlsf::bench
