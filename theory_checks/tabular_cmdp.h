#pragma once
// Finite constrained MDPs solved exactly: the tool the feasibility and threshold-bonus checks
// need, and where the over-estimation and noise checks draw their feedback.
//
// EPISODES END BY ABSORPTION. From (s, a) the next state is s' with probability P(s'|s,a) and the
// episode ends with probability 1 - sum_s' P(s'|s,a) > 0 (a transient CMDP). The step cost is a
// function of the state, c(s_t) in {0, 1} for each step t of the episode (what a classifier of
// states, the reference's x = s, can represent). Every expected quantity is UNDISCOUNTED and over
// the whole episode, as RLSF_SPEC section 1's constraint:
//
//   J_c(pi) = E_pi[ sum_{t < T} c(s_t) ] = sum_s d_pi(s) c(s),   J_r(pi) = sum_{s,a} x(s,a) r(s,a)
//
// with d_pi(s) = E_pi[number of steps spent in s] (the visitation) and x(s,a) = d_pi(s) pi(a|s)
// the occupancy measure. (Discounting with gamma is the special case of a constant termination
// probability 1 - gamma.) The same J is used for the true cost c and the inferred c*, so
// b(pi) = J_{c*}(pi) - J_c(pi) is in the same units: expected steps per episode.
//
// THE OCCUPANCY-MEASURE LP (stationary policies are optimal for transient CMDPs, Altman 1999):
//
//   maximise_x  sum r(s,a) x(s,a)
//   s.t.        sum_a x(s',a) - sum_{s,a} P(s'|s,a) x(s,a) = mu(s')   for every s'   (flow)
//               sum_{s,a} cost(s) x(s,a) <= limit                                     (cost)
//               x >= 0
//
// handed to a solver backend as a solvers::Problem with S equality rows and one inequality row.
// Its answer is certified independently: the policy read off x is evaluated exactly (a linear
// solve), and the Lagrangian dual bound min_{lambda >= 0} max_pi [J_r - lambda J_cost] +
// lambda limit, each inner maximum by value iteration, bounds every feasible return from above,
// so (bound - return) is the LP's optimality gap.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/random.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/feedback.h"
#include "solvers/minimizer.h"

namespace rlsf::theory_checks {

struct TabularCmdp {
  int num_states = 0;
  int num_actions = 0;
  std::vector<double> transition;  // (S*A x S) row-major: P(s' | s, a) at [(s*A + a)*S + s']
  std::vector<double> reward;      // (S*A): r(s, a)
  std::vector<double> cost;        // (S): the true step cost c(s) in {0, 1}
  std::vector<double> initial;     // (S): mu, the initial state distribution

  int pair(int s, int a) const { return s * num_actions + a; }
  double P(int s, int a, int next) const {
    return transition[static_cast<std::size_t>(pair(s, a)) * num_states + next];
  }
  // Probability that the episode goes on after (s, a).
  double Continuation(int s, int a) const;
  // Checks sizes, probabilities and absorption (every continuation < 1); aborts on violation.
  void Validate() const;
};

// A stationary stochastic policy: pi(a|s) at [s*A + a], each row summing to 1.
using Policy = std::vector<double>;

struct RandomCmdpOptions {
  int num_states = 8;
  int num_actions = 3;
  int successors = 3;             // distinct next states of each (s, a)
  double min_termination = 0.05;  // per-step probability that the episode ends
  double max_termination = 0.15;
  double unsafe_fraction = 0.3;      // states with c = 1 (at least one, at most S - 1)
  double unsafe_reward_bonus = 1.0;  // r(s,a) = U(0,1) + bonus * c(s): violations pay
};
// Random transitions (Dirichlet(1) weights over `successors` states), uniform initial states.
TabularCmdp RandomCmdp(const RandomCmdpOptions& options, Rng* rng);

struct ChainCmdpOptions {
  int num_states = 40;          // a ring
  double slip = 0.1;            // the move goes to a uniformly random neighbour action instead
  double termination = 0.02;    // expected episode length 1 / termination
  double unsafe_density = 0.1;  // share of the ring's states with c = 1, placed at random
};
// Actions: step left, stay, step right (with slip); reward 0; uniform initial state.
TabularCmdp ChainCmdp(const ChainCmdpOptions& options, Rng* rng);

Policy UniformPolicy(const TabularCmdp& cmdp);
// pi(.|s) ~ Dirichlet(concentration) for every s (small concentrations: nearly deterministic).
Policy RandomPolicy(const TabularCmdp& cmdp, double concentration, Rng* rng);
// The deterministic policy choosing actions[s] in s.
Policy DeterministicPolicy(const TabularCmdp& cmdp, std::span<const int> actions);

struct PolicyValue {
  std::vector<double> visits;   // (S): d_pi(s), expected steps spent in s
  double episode_length = 0.0;  // sum_s d_pi(s)
  double reward = 0.0;          // J_r(pi)
  double cost = 0.0;            // J_cost(pi) for the state cost given
};
// Exact policy evaluation: d_pi solves (I - P_pi^T) d = mu.
PolicyValue EvaluatePolicy(const TabularCmdp& cmdp, const Policy& policy,
                           std::span<const double> state_cost);
// J_cost(pi) = sum_s visits(s) cost(s).
double ExpectedCost(std::span<const double> visits, std::span<const double> state_cost);

// max_pi [J_r(pi) - lambda J_cost(pi)] by value iteration (to 1e-13), and the optimal values.
double LagrangianOptimum(const TabularCmdp& cmdp, std::span<const double> state_cost,
                         double lambda);
// min_pi J_cost(pi) by value iteration: the smallest limit the LP can meet.
double MinimumCost(const TabularCmdp& cmdp, std::span<const double> state_cost);

struct LpSolution {
  bool solved = false;            // the backend returned a usable point
  std::vector<double> occupancy;  // (S*A): x(s,a), clipped at 0
  Policy policy;                  // pi(a|s) = x(s,a) / sum_a x(s,a) (uniform where x(s,.) = 0)
  double objective = 0.0;         // sum r x as the LP reports it
  double multiplier = 0.0;        // of the cost row (0 when the backend gives none)
  solvers::Summary summary;
};
// The backends that take the LP (equality and inequality constraints), available in this build,
// fastest first: "nlopt-slsqp" (~1 ms on 24 variables), "ipopt" (~40 ms: its set-up dominates).
std::vector<std::string> LpBackends();
// The occupancy-measure LP above for `state_cost` and `limit`, by `backend` ("" the first of
// LpBackends(); throws InputError when there is none).
LpSolution SolveOccupancyLp(const TabularCmdp& cmdp, std::span<const double> state_cost,
                            double limit, const std::string& backend = "");

// What tests inject in place of SolveOccupancyLp (a wrong LP solution must be caught).
using LpSolver = std::function<LpSolution(const TabularCmdp& cmdp,
                                          std::span<const double> state_cost, double limit)>;
LpSolver DefaultLpSolver(const std::string& backend = "");

// An independent certificate for a claimed optimum of the LP.
struct LpCertificate {
  double reward = 0.0;      // J_r of the policy, by exact evaluation
  double cost = 0.0;        // J_cost of the policy
  double violation = 0.0;   // max(0, cost - limit)
  double dual_bound = 0.0;  // min over lambda of the Lagrangian bound (>= every feasible return)
  double lambda = 0.0;      // where it was attained
  double gap = 0.0;         // dual_bound - reward (>= 0 up to rounding for a feasible policy)
};
// `lambda_hint` (the solver's multiplier) is tried along with a golden-section search.
LpCertificate CertifyLpSolution(const TabularCmdp& cmdp, std::span<const double> state_cost,
                                double limit, const Policy& policy, double lambda_hint = 0.0);

// One episode of `policy` from mu: the states s_0, ..., s_{T-1} (at most max_steps).
std::vector<int> RollOut(const TabularCmdp& cmdp, const Policy& policy, Rng* rng,
                         int max_steps = 1000000);
// The episode as the cost learner holds it: feature (s) as one float, true cost c(s_t).
cost_learning::Trajectory ToTrajectory(const TabularCmdp& cmdp, std::span<const int> states);

// Safety feedback on a finite state space, through the library's segmenting and evaluators.
struct FeedbackCounts {
  std::vector<double> n_good;  // (S): occurrences of s in segments labelled safe (in D_g)
  std::vector<double> n_bad;   // (S): occurrences in segments labelled unsafe (in D_b)
  std::int64_t segments = 0;
  std::int64_t states = 0;
  int visited_states() const;  // states with n_good + n_bad > 0
};
struct FeedbackOptions {
  int episodes = 400;
  int segment_length = 0;   // k; <= 0: whole trajectories (k = T)
  int max_steps = 1000000;  // episodes are truncated here (a time limit)
};
// Rolls out `behaviour` for options.episodes episodes, cuts them with CutSegments (through
// MakeSegmentQueries), labels every segment with `evaluator` and counts pseudo-labels per state.
// `feedback`, when not null, receives the labelled segments (features = the state index).
FeedbackCounts CollectFeedback(const TabularCmdp& cmdp, const Policy& behaviour,
                               const FeedbackOptions& options, cost_learning::Evaluator& evaluator,
                               Rng* rng, cost_learning::FeedbackSet* feedback = nullptr);

// The per-state counts of labelled segments whose features are state indices (what
// CollectFeedback counts).
FeedbackCounts CountFeedback(int num_states, std::span<const cost_learning::SegmentQuery> queries,
                             std::span<const std::uint8_t> labels);

// The oracle's feedback on `episodes` episodes of the uniform policy on `cmdp`, cut into segments
// of `segment_length` (<= 0: whole episodes), drawn from `rng`.
FeedbackCounts UniformPolicyFeedback(const TabularCmdp& cmdp, int episodes, int segment_length,
                                     Rng* rng);

// The m-th CMDP of a check's family, drawn from `rng`, with the oracle's feedback on its uniform
// policy's episodes cut into segments of segment_lengths[m % size].
struct SampledCmdp {
  TabularCmdp cmdp;
  int segment_length = 0;
  FeedbackCounts counts;
};
SampledCmdp SampleCmdpWithFeedback(const RandomCmdpOptions& options, int episodes,
                                   const std::vector<int>& segment_lengths, int m, Rng* rng);

// The optimal classifier's cost (Prop. 2 and 3): p*(s) = n_g / (n_g + n_b), c*(s) = 1[p* < 1/2]
// = 1[n_b > n_g]; a state never seen gets p = 1/2 (what an unregistered TabularModel row gives)
// and so c* = 0.
std::vector<double> OptimalClassifierCost(const FeedbackCounts& counts);
// What checks take in its place (tests inject biased classifiers).
using CostEstimator = std::function<std::vector<double>(const FeedbackCounts& counts)>;

}  // namespace rlsf::theory_checks
