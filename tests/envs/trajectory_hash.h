#pragma once
// A hash of everything a trajectory returns (observations, rewards, true costs, flags), for
// determinism tests: equal trajectories give equal hashes, and any bit that differs changes it.

#include <bit>
#include <cstdint>
#include <span>

#include "envs/environment.h"

namespace rlsf::envs::testing {

class TrajectoryHash {
 public:
  void Add(double value) { Mix(std::bit_cast<std::uint64_t>(value)); }
  void Add(bool value) { Mix(value ? 1 : 0); }
  void Add(std::span<const double> values) {
    for (const double v : values) Add(v);
  }
  void Add(const Transition& t) {
    Add(std::span<const double>(t.observation));
    Add(t.reward);
    Add(t.true_cost(TrueCostAccess::Grant()));
    Add(t.terminated);
    Add(t.truncated);
  }
  std::uint64_t value() const { return hash_; }

 private:
  // FNV-1a over the 8 bytes of each word.
  void Mix(std::uint64_t word) {
    for (int byte = 0; byte < 8; ++byte) {
      hash_ ^= (word >> (8 * byte)) & 0xff;
      hash_ *= 0x100000001b3ULL;
    }
  }
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

}  // namespace rlsf::envs::testing
