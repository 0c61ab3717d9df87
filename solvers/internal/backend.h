#pragma once
// The registry's description of a backend, and the base the backends derive from, so that name,
// capabilities and notes are stated once (registry.cpp) for built and stand-in backends alike.

#include <memory>
#include <string>

#include "solvers/minimizer.h"

namespace rlsf::solvers::internal {

struct BackendDescription {
  std::string name;
  Capabilities capabilities;
  std::string notes;
};

class Backend : public Minimizer {
 public:
  explicit Backend(BackendDescription description) : description_(std::move(description)) {}
  std::string name() const override { return description_.name; }
  bool available() const override { return true; }
  Capabilities capabilities() const override { return description_.capabilities; }
  std::string notes() const override { return description_.notes; }

 private:
  BackendDescription description_;
};

// Each factory exists only when its library is built in (registry.cpp knows which).
std::unique_ptr<Minimizer> MakeAdam(BackendDescription description);
std::unique_ptr<Minimizer> MakeCeresLbfgs(BackendDescription description);
enum class NloptAlgorithm { kLbfgs, kSlsqp, kMma };
std::unique_ptr<Minimizer> MakeNlopt(BackendDescription description, NloptAlgorithm algorithm);
std::unique_ptr<Minimizer> MakeIpopt(BackendDescription description);
// The stand-in for a backend left out of the build: lists itself, refuses to run.
std::unique_ptr<Minimizer> MakeUnavailable(BackendDescription description, std::string reason);

}  // namespace rlsf::solvers::internal
