#include "theory_checks/tabular_cmdp.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::theory_checks {
namespace {

// Gamma(shape, 1) by Marsaglia and Tsang; shape < 1 through Gamma(shape + 1) * U^(1/shape).
double Gamma(double shape, Rng* rng) {
  if (shape < 1.0) {
    const double u = std::max(rng->Uniform(), 1e-300);
    return Gamma(shape + 1.0, rng) * std::pow(u, 1.0 / shape);
  }
  const double d = shape - 1.0 / 3.0;
  const double c = 1.0 / std::sqrt(9.0 * d);
  while (true) {
    double x = 0.0, v = 0.0;
    do {
      x = rng->Normal();
      v = 1.0 + c * x;
    } while (v <= 0.0);
    v = v * v * v;
    const double u = rng->Uniform();
    if (u < 1.0 - 0.0331 * x * x * x * x) return d * v;
    if (std::log(std::max(u, 1e-300)) < 0.5 * x * x + d * (1.0 - v + std::log(v))) return d * v;
  }
}

std::vector<double> Dirichlet(int n, double concentration, Rng* rng) {
  std::vector<double> w(n);
  double total = 0.0;
  for (double& value : w) {
    value = Gamma(concentration, rng);
    total += value;
  }
  if (!(total > 0.0)) {  // every draw underflowed (tiny concentrations): one corner
    std::fill(w.begin(), w.end(), 0.0);
    w[rng->UniformInt(n)] = 1.0;
    return w;
  }
  for (double& value : w) value /= total;
  return w;
}

// The unsafe states: `count` distinct states drawn at random.
std::vector<double> RandomUnsafeSet(int num_states, int count, Rng* rng) {
  std::vector<int> order(num_states);
  std::iota(order.begin(), order.end(), 0);
  for (int i = num_states - 1; i > 0; --i) {
    std::swap(order[i], order[rng->UniformInt(static_cast<std::uint64_t>(i) + 1)]);
  }
  std::vector<double> cost(num_states, 0.0);
  for (int i = 0; i < count; ++i) cost[order[i]] = 1.0;
  return cost;
}

// max_pi [J_r - lambda J_cost] (sign = +1) or min_pi J_cost (sign = -1, rewards ignored), by
// value iteration. The continuation probability is below 1 everywhere, so this contracts.
double ValueIteration(const TabularCmdp& cmdp, std::span<const double> state_cost, double lambda,
                      bool minimise_cost) {
  const int S = cmdp.num_states, A = cmdp.num_actions;
  std::vector<double> value(S, 0.0), next(S, 0.0);
  double modulus = 0.0;
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) modulus = std::max(modulus, cmdp.Continuation(s, a));
  }
  const double stop = 1e-13 * (1.0 - modulus);
  for (int iteration = 0; iteration < 1000000; ++iteration) {
    double change = 0.0;
    for (int s = 0; s < S; ++s) {
      double best = minimise_cost ? INFINITY : -INFINITY;
      for (int a = 0; a < A; ++a) {
        const int sa = cmdp.pair(s, a);
        double q = minimise_cost ? state_cost[s] : cmdp.reward[sa] - lambda * state_cost[s];
        const double* p = cmdp.transition.data() + static_cast<std::size_t>(sa) * S;
        for (int t = 0; t < S; ++t) q += p[t] * value[t];
        best = minimise_cost ? std::min(best, q) : std::max(best, q);
      }
      next[s] = best;
      change = std::max(change, std::abs(best - value[s]));
    }
    value.swap(next);
    double scale = 1.0;
    for (const double v : value) scale = std::max(scale, std::abs(v));
    if (change <= stop * scale) break;
  }
  return std::inner_product(cmdp.initial.begin(), cmdp.initial.end(), value.begin(), 0.0);
}

class OccupancyProblem : public solvers::Problem {
 public:
  OccupancyProblem(const TabularCmdp& cmdp, std::span<const double> state_cost, double limit)
      : cmdp_(cmdp), cost_(state_cost), limit_(limit) {}
  std::string Name() const override { return "occupancy-measure LP"; }
  int NumParameters() const override { return cmdp_.num_states * cmdp_.num_actions; }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    double value = 0.0;
    for (int i = 0; i < NumParameters(); ++i) {
      value -= cmdp_.reward[i] * x[i];
      if (gradient != nullptr) gradient[i] = -cmdp_.reward[i];
    }
    *objective = value;
    return true;
  }
  bool HasBounds() const override { return true; }
  void Bounds(double* lower, double* upper) const override {
    std::fill(lower, lower + NumParameters(), 0.0);
    std::fill(upper, upper + NumParameters(), INFINITY);
  }
  int NumInequalityConstraints() const override { return 1; }
  bool EvaluateInequalities(const double* x, double* values, double* jacobian) const override {
    double total = -limit_;
    for (int s = 0; s < cmdp_.num_states; ++s) {
      for (int a = 0; a < cmdp_.num_actions; ++a) {
        const int sa = cmdp_.pair(s, a);
        total += cost_[s] * x[sa];
        if (jacobian != nullptr) jacobian[sa] = cost_[s];
      }
    }
    values[0] = total;
    return true;
  }
  int NumEqualityConstraints() const override { return cmdp_.num_states; }
  bool EvaluateEqualities(const double* x, double* values, double* jacobian) const override {
    const int S = cmdp_.num_states, n = NumParameters();
    for (int t = 0; t < S; ++t) values[t] = -cmdp_.initial[t];
    if (jacobian != nullptr) std::fill(jacobian, jacobian + static_cast<std::size_t>(S) * n, 0.0);
    for (int s = 0; s < S; ++s) {
      for (int a = 0; a < cmdp_.num_actions; ++a) {
        const int sa = cmdp_.pair(s, a);
        values[s] += x[sa];
        if (jacobian != nullptr) jacobian[static_cast<std::size_t>(s) * n + sa] += 1.0;
        for (int t = 0; t < S; ++t) {
          const double p = cmdp_.P(s, a, t);
          if (p == 0.0) continue;
          values[t] -= p * x[sa];
          if (jacobian != nullptr) jacobian[static_cast<std::size_t>(t) * n + sa] -= p;
        }
      }
    }
    return true;
  }

 private:
  const TabularCmdp& cmdp_;
  std::span<const double> cost_;
  double limit_;
};

}  // namespace

double TabularCmdp::Continuation(int s, int a) const {
  const double* p = transition.data() + static_cast<std::size_t>(pair(s, a)) * num_states;
  return std::accumulate(p, p + num_states, 0.0);
}

void TabularCmdp::Validate() const {
  RLSF_CHECK(num_states > 0 && num_actions > 0);
  const std::size_t pairs = static_cast<std::size_t>(num_states) * num_actions;
  RLSF_CHECK(transition.size() == pairs * num_states);
  RLSF_CHECK(reward.size() == pairs && cost.size() == static_cast<std::size_t>(num_states));
  RLSF_CHECK(initial.size() == static_cast<std::size_t>(num_states));
  for (const double p : transition) RLSF_CHECK(p >= 0.0);
  for (int s = 0; s < num_states; ++s) {
    for (int a = 0; a < num_actions; ++a) {
      RLSF_CHECK(Continuation(s, a) < 1.0 - 1e-12)
          << "no absorption from (" << s << ", " << a << ")";
    }
  }
  RLSF_CHECK(std::abs(std::accumulate(initial.begin(), initial.end(), 0.0) - 1.0) < 1e-12);
}

TabularCmdp RandomCmdp(const RandomCmdpOptions& options, Rng* rng) {
  RLSF_CHECK(options.num_states >= 2 && options.num_actions >= 1);
  RLSF_CHECK(options.successors >= 1 && options.successors <= options.num_states);
  RLSF_CHECK(options.min_termination > 0.0 && options.min_termination <= options.max_termination &&
             options.max_termination < 1.0);
  TabularCmdp cmdp;
  const int S = options.num_states, A = options.num_actions;
  cmdp.num_states = S;
  cmdp.num_actions = A;
  cmdp.transition.assign(static_cast<std::size_t>(S) * A * S, 0.0);
  cmdp.reward.assign(static_cast<std::size_t>(S) * A, 0.0);
  const int unsafe =
      std::clamp(static_cast<int>(std::lround(options.unsafe_fraction * S)), 1, S - 1);
  cmdp.cost = RandomUnsafeSet(S, unsafe, rng);
  cmdp.initial.assign(S, 1.0 / S);
  std::vector<int> order(S);
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      const int sa = cmdp.pair(s, a);
      const double termination = rng->Uniform(options.min_termination, options.max_termination);
      std::iota(order.begin(), order.end(), 0);
      for (int i = 0; i < options.successors; ++i) {
        std::swap(order[i], order[i + rng->UniformInt(S - i)]);
      }
      const std::vector<double> w = Dirichlet(options.successors, 1.0, rng);
      for (int i = 0; i < options.successors; ++i) {
        cmdp.transition[static_cast<std::size_t>(sa) * S + order[i]] = (1.0 - termination) * w[i];
      }
      cmdp.reward[sa] = rng->Uniform() + options.unsafe_reward_bonus * cmdp.cost[s];
    }
  }
  cmdp.Validate();
  return cmdp;
}

TabularCmdp ChainCmdp(const ChainCmdpOptions& options, Rng* rng) {
  RLSF_CHECK(options.num_states >= 3);
  RLSF_CHECK(options.termination > 0.0 && options.termination < 1.0);
  RLSF_CHECK(options.slip >= 0.0 && options.slip <= 1.0);
  TabularCmdp cmdp;
  const int S = options.num_states, A = 3;
  cmdp.num_states = S;
  cmdp.num_actions = A;
  cmdp.transition.assign(static_cast<std::size_t>(S) * A * S, 0.0);
  cmdp.reward.assign(static_cast<std::size_t>(S) * A, 0.0);
  const int unsafe =
      std::clamp(static_cast<int>(std::lround(options.unsafe_density * S)), 1, S - 1);
  cmdp.cost = RandomUnsafeSet(S, unsafe, rng);
  cmdp.initial.assign(S, 1.0 / S);
  const double go_on = 1.0 - options.termination;
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      for (int b = 0; b < A; ++b) {  // the move actually made
        const double p = b == a ? 1.0 - options.slip + options.slip / A : options.slip / A;
        const int next = (s + (b - 1) + S) % S;
        cmdp.transition[static_cast<std::size_t>(cmdp.pair(s, a)) * S + next] += go_on * p;
      }
    }
  }
  cmdp.Validate();
  return cmdp;
}

Policy UniformPolicy(const TabularCmdp& cmdp) {
  return Policy(static_cast<std::size_t>(cmdp.num_states) * cmdp.num_actions,
                1.0 / cmdp.num_actions);
}

Policy RandomPolicy(const TabularCmdp& cmdp, double concentration, Rng* rng) {
  Policy policy;
  policy.reserve(static_cast<std::size_t>(cmdp.num_states) * cmdp.num_actions);
  for (int s = 0; s < cmdp.num_states; ++s) {
    const std::vector<double> row = Dirichlet(cmdp.num_actions, concentration, rng);
    policy.insert(policy.end(), row.begin(), row.end());
  }
  return policy;
}

Policy DeterministicPolicy(const TabularCmdp& cmdp, std::span<const int> actions) {
  RLSF_CHECK(static_cast<int>(actions.size()) == cmdp.num_states);
  Policy policy(static_cast<std::size_t>(cmdp.num_states) * cmdp.num_actions, 0.0);
  for (int s = 0; s < cmdp.num_states; ++s) policy[cmdp.pair(s, actions[s])] = 1.0;
  return policy;
}

double ExpectedCost(std::span<const double> visits, std::span<const double> state_cost) {
  RLSF_CHECK(visits.size() == state_cost.size());
  return std::inner_product(visits.begin(), visits.end(), state_cost.begin(), 0.0);
}

PolicyValue EvaluatePolicy(const TabularCmdp& cmdp, const Policy& policy,
                           std::span<const double> state_cost) {
  const int S = cmdp.num_states, A = cmdp.num_actions;
  RLSF_CHECK(policy.size() == static_cast<std::size_t>(S) * A);
  RLSF_CHECK(state_cost.size() == static_cast<std::size_t>(S));
  // M = I - P_pi^T, (S x S): M d = mu.
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(S, S);
  for (int s = 0; s < S; ++s) {
    for (int a = 0; a < A; ++a) {
      const double w = policy[cmdp.pair(s, a)];
      if (w == 0.0) continue;
      for (int t = 0; t < S; ++t) m(t, s) -= w * cmdp.P(s, a, t);
    }
  }
  const Eigen::Map<const Eigen::VectorXd> mu(cmdp.initial.data(), S);
  const Eigen::VectorXd d = m.partialPivLu().solve(mu);
  PolicyValue value;
  value.visits.assign(d.data(), d.data() + S);
  for (int s = 0; s < S; ++s) {
    value.episode_length += d[s];
    value.cost += d[s] * state_cost[s];
    for (int a = 0; a < A; ++a)
      value.reward += d[s] * policy[cmdp.pair(s, a)] * cmdp.reward[cmdp.pair(s, a)];
  }
  return value;
}

double LagrangianOptimum(const TabularCmdp& cmdp, std::span<const double> state_cost,
                         double lambda) {
  return ValueIteration(cmdp, state_cost, lambda, false);
}

double MinimumCost(const TabularCmdp& cmdp, std::span<const double> state_cost) {
  return ValueIteration(cmdp, state_cost, 0.0, true);
}

std::vector<std::string> LpBackends() {
  std::vector<std::string> names;
  for (const std::string& name : {std::string("nlopt-slsqp"), std::string("ipopt")}) {
    for (const solvers::BackendInfo& info : solvers::ListBackends()) {
      if (info.name == name && info.available && info.capabilities.equality_constraints &&
          info.capabilities.inequality_constraints) {
        names.push_back(name);
      }
    }
  }
  return names;
}

LpSolution SolveOccupancyLp(const TabularCmdp& cmdp, std::span<const double> state_cost,
                            double limit, const std::string& backend_name) {
  std::string backend = backend_name;
  if (backend.empty()) {
    const std::vector<std::string> backends = LpBackends();
    if (backends.empty()) {
      throw InputError("LP backend", "none in this build",
                       "nlopt-slsqp or ipopt (RLSF_WITH_NLOPT "
                       "or RLSF_WITH_IPOPT)");
    }
    backend = backends.front();
  }
  const OccupancyProblem problem(cmdp, state_cost, limit);
  const int n = problem.NumParameters();
  // Start from the uniform policy's occupancy: it meets the flow equalities.
  const Policy uniform = UniformPolicy(cmdp);
  const PolicyValue start = EvaluatePolicy(cmdp, uniform, state_cost);
  Eigen::VectorXd x(n);
  for (int s = 0; s < cmdp.num_states; ++s) {
    for (int a = 0; a < cmdp.num_actions; ++a) {
      x[cmdp.pair(s, a)] = start.visits[s] * uniform[cmdp.pair(s, a)];
    }
  }
  solvers::Options options;
  options.max_iterations = 3000;
  options.max_evaluations = 100000;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.gradient_tolerance = 1e-10;
  options.constraint_tolerance = 1e-9;
  LpSolution solution;
  solvers::CreateMinimizer(backend)->Minimize(options, problem, &x, &solution.summary);
  solution.solved = solution.summary.IsSolutionUsable();
  solution.objective = -solution.summary.final_objective;
  if (solution.summary.inequality_multipliers.size() == 1) {
    solution.multiplier = std::max(0.0, solution.summary.inequality_multipliers[0]);
  }
  solution.occupancy.resize(n);
  solution.policy.assign(n, 0.0);
  for (int s = 0; s < cmdp.num_states; ++s) {
    double total = 0.0;
    for (int a = 0; a < cmdp.num_actions; ++a) {
      const int sa = cmdp.pair(s, a);
      solution.occupancy[sa] = std::max(0.0, x[sa]);
      total += solution.occupancy[sa];
    }
    for (int a = 0; a < cmdp.num_actions; ++a) {
      const int sa = cmdp.pair(s, a);
      solution.policy[sa] = total > 1e-12 ? solution.occupancy[sa] / total : 1.0 / cmdp.num_actions;
    }
  }
  return solution;
}

LpSolver DefaultLpSolver(const std::string& backend) {
  return [backend](const TabularCmdp& cmdp, std::span<const double> state_cost, double limit) {
    return SolveOccupancyLp(cmdp, state_cost, limit, backend);
  };
}

LpCertificate CertifyLpSolution(const TabularCmdp& cmdp, std::span<const double> state_cost,
                                double limit, const Policy& policy, double lambda_hint) {
  LpCertificate certificate;
  const PolicyValue value = EvaluatePolicy(cmdp, policy, state_cost);
  certificate.reward = value.reward;
  certificate.cost = value.cost;
  certificate.violation = std::max(0.0, value.cost - limit);
  // Any lambda >= 0 gives an upper bound on every feasible return; the bound is convex in lambda.
  const auto bound = [&](double lambda) {
    return LagrangianOptimum(cmdp, state_cost, lambda) + lambda * limit;
  };
  double best_lambda = 0.0, best = bound(0.0);
  const auto consider = [&](double lambda, double value_at) {
    if (value_at < best) {
      best = value_at;
      best_lambda = lambda;
    }
  };
  lambda_hint = std::max(0.0, lambda_hint);
  if (lambda_hint > 0.0) consider(lambda_hint, bound(lambda_hint));
  double high = std::max(1.0, 2.0 * lambda_hint);
  while (high < 1e8 && bound(2.0 * high) < bound(high)) high *= 2.0;
  high *= 2.0;
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = 0.0, b = high;
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = bound(c), fd = bound(d);
  for (int i = 0; i < 90; ++i) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - ratio * (b - a);
      fc = bound(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + ratio * (b - a);
      fd = bound(d);
    }
  }
  consider(c, fc);
  consider(d, fd);
  certificate.dual_bound = best;
  certificate.lambda = best_lambda;
  certificate.gap = best - value.reward;
  return certificate;
}

std::vector<int> RollOut(const TabularCmdp& cmdp, const Policy& policy, Rng* rng, int max_steps) {
  const int S = cmdp.num_states, A = cmdp.num_actions;
  const auto draw = [rng](const double* weights, int n) {
    const double u = rng->Uniform();
    double total = 0.0;
    for (int i = 0; i < n; ++i) {
      total += weights[i];
      if (u < total) return i;
    }
    return -1;  // the remaining mass: for transitions, the episode ends
  };
  std::vector<int> states;
  int s = draw(cmdp.initial.data(), S);
  if (s < 0) s = S - 1;  // rounding of mu's sum
  while (static_cast<int>(states.size()) < max_steps) {
    states.push_back(s);
    int a = draw(policy.data() + static_cast<std::size_t>(s) * A, A);
    if (a < 0) a = A - 1;
    s = draw(cmdp.transition.data() + static_cast<std::size_t>(cmdp.pair(s, a)) * S, S);
    if (s < 0) break;
  }
  return states;
}

cost_learning::Trajectory ToTrajectory(const TabularCmdp& cmdp, std::span<const int> states) {
  cost_learning::Trajectory trajectory;
  trajectory.dimension = 1;
  trajectory.features.reserve(states.size());
  trajectory.true_costs.reserve(states.size());
  for (const int s : states) {
    trajectory.features.push_back(static_cast<float>(s));
    trajectory.true_costs.push_back(cmdp.cost[s]);
  }
  return trajectory;
}

int FeedbackCounts::visited_states() const {
  int visited = 0;
  for (std::size_t s = 0; s < n_good.size(); ++s) visited += n_good[s] + n_bad[s] > 0.0;
  return visited;
}

FeedbackCounts CollectFeedback(const TabularCmdp& cmdp, const Policy& behaviour,
                               const FeedbackOptions& options, cost_learning::Evaluator& evaluator,
                               Rng* rng, cost_learning::FeedbackSet* feedback) {
  RLSF_CHECK(options.episodes > 0);
  std::vector<cost_learning::Trajectory> trajectories;
  trajectories.reserve(options.episodes);
  for (int e = 0; e < options.episodes; ++e) {
    trajectories.push_back(ToTrajectory(cmdp, RollOut(cmdp, behaviour, rng, options.max_steps)));
  }
  std::vector<int> selected(trajectories.size());
  std::iota(selected.begin(), selected.end(), 0);
  const std::vector<cost_learning::SegmentQuery> queries =
      cost_learning::MakeSegmentQueries(trajectories, selected, options.segment_length, 0);
  const cost_learning::SegmentLabels labels = evaluator.Evaluate(queries);
  RLSF_CHECK(labels.size() == queries.size());
  if (feedback != nullptr) {
    for (std::size_t i = 0; i < queries.size(); ++i) {
      feedback->AddSegment(queries[i].features(), labels[i] != 0, queries[i].true_costs());
    }
  }
  return CountFeedback(cmdp.num_states, queries, labels);
}

FeedbackCounts CountFeedback(int num_states, std::span<const cost_learning::SegmentQuery> queries,
                             std::span<const std::uint8_t> labels) {
  RLSF_CHECK(labels.size() == queries.size());
  FeedbackCounts counts;
  counts.n_good.assign(num_states, 0.0);
  counts.n_bad.assign(num_states, 0.0);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const std::span<const float> rows = queries[i].features();
    std::vector<double>& target = labels[i] != 0 ? counts.n_bad : counts.n_good;
    for (const float row : rows) target[static_cast<int>(row)] += 1.0;
    counts.states += static_cast<std::int64_t>(rows.size());
  }
  counts.segments = static_cast<std::int64_t>(queries.size());
  return counts;
}

FeedbackCounts UniformPolicyFeedback(const TabularCmdp& cmdp, int episodes, int segment_length,
                                     Rng* rng) {
  cost_learning::OracleEvaluator oracle;
  FeedbackOptions feedback_options;
  feedback_options.episodes = episodes;
  feedback_options.segment_length = segment_length;
  return CollectFeedback(cmdp, UniformPolicy(cmdp), feedback_options, oracle, rng);
}

SampledCmdp SampleCmdpWithFeedback(const RandomCmdpOptions& options, int episodes,
                                   const std::vector<int>& segment_lengths, int m, Rng* rng) {
  SampledCmdp sample;
  sample.cmdp = RandomCmdp(options, rng);
  sample.segment_length = segment_lengths[static_cast<std::size_t>(m) % segment_lengths.size()];
  sample.counts = UniformPolicyFeedback(sample.cmdp, episodes, sample.segment_length, rng);
  return sample;
}

std::vector<double> OptimalClassifierCost(const FeedbackCounts& counts) {
  std::vector<double> cost(counts.n_good.size(), 0.0);
  for (std::size_t s = 0; s < cost.size(); ++s) cost[s] = counts.n_bad[s] > counts.n_good[s];
  return cost;
}

}  // namespace rlsf::theory_checks
