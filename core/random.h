#pragma once
// Seeded random streams. Every random draw in the library comes from an Rng derived from the run's
// seed and a stream name, so that runs are reproducible and independent parts (each environment,
// the policy's noise, the selector, ...) never share a stream. The generator (xoshiro256++) and the
// distributions are our own, so the same seed gives the same draws on every platform and standard
// library (std::normal_distribution does not promise that).

#include <array>
#include <cstdint>
#include <string_view>

namespace rlsf {

// A seed for the stream `name`[`index`] of the run seeded with `run_seed`.
std::uint64_t DeriveSeed(std::uint64_t run_seed, std::string_view name, std::uint64_t index = 0);

class Rng {
 public:
  using result_type = std::uint64_t;
  using State = std::array<std::uint64_t, 4>;

  explicit Rng(std::uint64_t seed = 0);
  // The stream `name`[`index`] of the run seeded with `run_seed`.
  Rng(std::uint64_t run_seed, std::string_view name, std::uint64_t index = 0)
      : Rng(DeriveSeed(run_seed, name, index)) {}

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() { return Next(); }
  std::uint64_t Next();

  double Uniform();  // [0, 1), 53 random bits
  double Uniform(double low, double high) { return low + (high - low) * Uniform(); }
  std::uint64_t UniformInt(std::uint64_t n);  // [0, n), unbiased; n > 0
  double Normal();                            // standard normal (Box-Muller)
  bool Bernoulli(double probability) { return Uniform() < probability; }

  // Everything needed to resume the stream exactly (checkpoints).
  const State& state() const { return state_; }
  void set_state(const State& state) { state_ = state; }

 private:
  State state_;
};

}  // namespace rlsf
