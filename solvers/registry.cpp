// The backends by name. A backend whose library is left out of the build (RLSF_WITH_X=OFF) is
// still listed, as a stand-in that reports "not available" and refuses to run.

#include <fmt/format.h>

#include <functional>

#include "core/error.h"
#include "solvers/internal/backend.h"
#include "solvers/minimizer.h"

namespace rlsf::solvers {
namespace {

using internal::BackendDescription;
using Factory = std::function<std::unique_ptr<Minimizer>(BackendDescription)>;

}  // namespace

namespace internal {

class Unavailable : public Backend {
 public:
  Unavailable(BackendDescription description, std::string reason)
      : Backend(std::move(description)), reason_(std::move(reason)) {}
  bool available() const override { return false; }
  std::string unavailable_reason() const override { return reason_; }

 protected:
  void DoMinimize(const Options&, const Problem&, Eigen::VectorXd*, Summary*) const override {}

 private:
  std::string reason_;
};

std::unique_ptr<Minimizer> MakeUnavailable(BackendDescription description, std::string reason) {
  return std::make_unique<Unavailable>(std::move(description), std::move(reason));
}

}  // namespace internal

namespace {

struct Entry {
  BackendDescription description;
  Factory factory;     // null when the library is not built in
  const char* option;  // the CMake option that builds it in
};

Capabilities Caps(bool bounds, bool inequality, bool equality, bool stochastic) {
  Capabilities c;
  c.bounds = bounds;
  c.inequality_constraints = inequality;
  c.equality_constraints = equality;
  c.stochastic = stochastic;
  c.deterministic = !stochastic;
  return c;
}

template <internal::NloptAlgorithm algorithm>
std::unique_ptr<Minimizer> NloptFactory(BackendDescription description) {
  return internal::MakeNlopt(std::move(description), algorithm);
}

const std::vector<Entry>& Entries() {
  static const std::vector<Entry> entries = {
      {{"ceres-lbfgs", Caps(false, false, false, false),
        "Ceres GradientProblemSolver, L-BFGS with a Wolfe line search; unconstrained only"},
#if RLSF_HAVE_CERES
       internal::MakeCeresLbfgs,
#else
       nullptr,
#endif
       "RLSF_WITH_CERES"},
      {{"nlopt-lbfgs", Caps(true, false, false, false),
        "NLopt LD_LBFGS (low-storage BFGS); bounds only"},
#if RLSF_HAVE_NLOPT
       NloptFactory<internal::NloptAlgorithm::kLbfgs>,
#else
       nullptr,
#endif
       "RLSF_WITH_NLOPT"},
      {{"nlopt-slsqp", Caps(true, true, true, false),
        "NLopt LD_SLSQP (sequential quadratic programming); its quasi-Newton matrix is dense "
        "(n x n memory, O(n^3) a step): for small problems only, up to a few hundred variables"},
#if RLSF_HAVE_NLOPT
       NloptFactory<internal::NloptAlgorithm::kSlsqp>,
#else
       nullptr,
#endif
       "RLSF_WITH_NLOPT"},
      {{"nlopt-mma", Caps(true, true, false, false),
        "NLopt LD_MMA (method of moving asymptotes); inequality constraints only, built for many "
        "variables and few constraints; give it finite bounds on nonconvex problems (unbounded, "
        "it stalls on the 100-dimensional Rosenbrock)"},
#if RLSF_HAVE_NLOPT
       NloptFactory<internal::NloptAlgorithm::kMma>,
#else
       nullptr,
#endif
       "RLSF_WITH_NLOPT"},
      {{"ipopt", Caps(true, true, true, false),
        "Ipopt interior point with a limited-memory Hessian, MUMPS linear solver; returns its own "
        "constraint multipliers; silent by default"},
#if RLSF_HAVE_IPOPT
       internal::MakeIpopt,
#else
       nullptr,
#endif
       "RLSF_WITH_IPOPT"},
      {{"adam", Caps(true, false, false, true),
        "built-in Adam; stochastic minibatches when the problem offers samples; bounds by "
        "projection; learning rate, gradient-norm clip, warm-startable moments"},
       internal::MakeAdam,
       ""},
  };
  return entries;
}

std::unique_ptr<Minimizer> Build(const Entry& entry) {
  if (entry.factory) return entry.factory(entry.description);
  return internal::MakeUnavailable(
      entry.description,
      fmt::format("this build has {}=OFF (reconfigure with -D{}=ON)", entry.option, entry.option));
}

}  // namespace

std::vector<std::string> BackendNames() {
  std::vector<std::string> names;
  for (const Entry& entry : Entries()) names.push_back(entry.description.name);
  return names;
}

std::vector<BackendInfo> ListBackends() {
  std::vector<BackendInfo> list;
  for (const Entry& entry : Entries()) {
    const std::unique_ptr<Minimizer> minimizer = Build(entry);
    list.push_back({minimizer->name(), minimizer->available(), minimizer->unavailable_reason(),
                    minimizer->capabilities(), minimizer->notes()});
  }
  return list;
}

std::unique_ptr<Minimizer> CreateMinimizer(const std::string& name) {
  for (const Entry& entry : Entries()) {
    if (entry.description.name == name) return Build(entry);
  }
  throw InputError("solver", name, "one of " + JoinNames(BackendNames()));
}

}  // namespace rlsf::solvers
