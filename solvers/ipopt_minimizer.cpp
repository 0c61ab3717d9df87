// ipopt: Ipopt's interior-point method with a limited-memory Hessian (no second derivatives
// needed) and MUMPS, silent unless Options::Ipopt::print_level says otherwise. Ipopt's own
// constraint multipliers are returned (its Lagrangian is f + lambda'g, the same sign convention as
// Summary's). No exception leaves a TNLP callback: the Evaluator catches, and the adapter returns
// false (an evaluation failure) or stops through intermediate_callback.

#include <fmt/format.h>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "solvers/internal/backend.h"
#include "solvers/internal/evaluator.h"

namespace rlsf::solvers::internal {
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr double kIpoptInfinity = 1e19;  // nlp_{lower,upper}_bound_inf defaults

class Nlp : public Ipopt::TNLP {
 public:
  Nlp(const Problem& problem, Evaluator* evaluator, Eigen::VectorXd* x)
      : problem_(problem),
        evaluator_(evaluator),
        x_(x),
        n_(problem.NumParameters()),
        m_in_(problem.NumInequalityConstraints()),
        m_eq_(problem.NumEqualityConstraints()),
        gradient_(n_),
        constraints_(m_in_ + m_eq_),
        jacobian_(static_cast<std::size_t>(m_in_ + m_eq_) * n_) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_in_ + m_eq_;
    nnz_jac_g = m * n_;  // dense
    nnz_h_lag = 0;       // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    problem_.Bounds(x_l, x_u);
    for (Index i = 0; i < n; ++i) {
      if (!std::isfinite(x_l[i])) x_l[i] = -kIpoptInfinity;
      if (!std::isfinite(x_u[i])) x_u[i] = kIpoptInfinity;
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = i < m_in_ ? -kIpoptInfinity : 0.0;
      g_u[i] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    std::memcpy(x, x_->data(), sizeof(Number) * n);
    return true;
  }

  bool eval_f(Index, const Number* x, bool new_x, Number& obj_value) override {
    if (!UpdateObjective(x, new_x)) return false;
    obj_value = objective_;
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* grad_f) override {
    if (!UpdateObjective(x, new_x)) return false;
    std::memcpy(grad_f, gradient_.data(), sizeof(Number) * n);
    return true;
  }

  bool eval_g(Index, const Number* x, bool new_x, Index m, Number* g) override {
    if (!UpdateConstraints(x, new_x)) return false;
    std::memcpy(g, constraints_.data(), sizeof(Number) * m);
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool new_x, Index m, Index nele_jac, Index* iRow,
                  Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index row = 0, k = 0; row < m; ++row) {
        for (Index col = 0; col < n_; ++col, ++k) {
          iRow[k] = row;
          jCol[k] = col;
        }
      }
      return true;
    }
    if (!UpdateConstraints(x, new_x)) return false;
    std::memcpy(values, jacobian_.data(), sizeof(Number) * nele_jac);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    *x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    multipliers_ = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    finalized_ = true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number inf_pr,
                             Number, Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (iter == 0) return !evaluator_->failed();
    return evaluator_->EndIteration(iter, obj_value, inf_pr);
  }

  bool finalized() const { return finalized_; }
  const Eigen::VectorXd& multipliers() const { return multipliers_; }
  int iterations() const { return iterations_; }

 private:
  // Ipopt asks for f and its gradient separately; the problem computes both at once.
  bool UpdateObjective(const Number* x, bool new_x) {
    if (new_x) constraints_ready_ = false;
    if (new_x || !objective_ready_) {
      objective_ready_ = evaluator_->Objective(x, &objective_, gradient_.data());
    }
    return objective_ready_;
  }

  bool UpdateConstraints(const Number* x, bool new_x) {
    if (new_x) objective_ready_ = false;
    if (new_x || !constraints_ready_) {
      bool ok = true;
      if (m_in_ > 0) ok = evaluator_->Inequalities(x, constraints_.data(), jacobian_.data());
      if (ok && m_eq_ > 0) {
        ok = evaluator_->Equalities(x, constraints_.data() + m_in_,
                                    jacobian_.data() + static_cast<std::size_t>(m_in_) * n_);
      }
      constraints_ready_ = ok;
    }
    return constraints_ready_;
  }

  const Problem& problem_;
  Evaluator* evaluator_;
  Eigen::VectorXd* x_;
  const int n_, m_in_, m_eq_;
  double objective_ = 0.0;
  std::vector<double> gradient_, constraints_, jacobian_;  // jacobian_ row-major (m x n)
  bool objective_ready_ = false, constraints_ready_ = false, finalized_ = false;
  Eigen::VectorXd multipliers_;
  int iterations_ = 0;
};

const char* StatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "Unknown";
}

class IpoptMinimizer : public Backend {
 public:
  using Backend::Backend;

 protected:
  void DoMinimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                  Summary* summary) const override;
};

void IpoptMinimizer::DoMinimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                                Summary* summary) const {
  Evaluator evaluator(options, problem);
  Ipopt::SmartPtr<Nlp> nlp = new Nlp(problem, &evaluator, x);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& list = *app->Options();
  list.SetStringValue("sb", "yes");  // no banner
  list.SetIntegerValue("print_level", options.verbosity > 0 ? std::max(options.ipopt.print_level, 5)
                                                            : options.ipopt.print_level);
  list.SetStringValue("hessian_approximation", options.ipopt.hessian_approximation);
  list.SetIntegerValue("limited_memory_max_history", options.lbfgs.memory);
  list.SetStringValue("linear_solver", options.ipopt.linear_solver);
  list.SetStringValue("mu_strategy", options.ipopt.mu_strategy);
  if (options.ipopt.linear_solver == "mumps") {
    list.SetIntegerValue("mumps_pivot_order", options.ipopt.mumps_pivot_order);
  }
  list.SetIntegerValue("max_iter", options.max_iterations);
  list.SetNumericValue("tol", options.gradient_tolerance);
  list.SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  // Ipopt relaxes bounds and constraints by this factor; keep it inside our feasibility test.
  list.SetNumericValue("bound_relax_factor", 0.01 * options.constraint_tolerance);

  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(nlp);

  summary->iterations = nlp->iterations();
  summary->evaluations = evaluator.evaluations();
  summary->native_status = static_cast<int>(status);
  summary->native_status_name = StatusName(status);
  summary->message = fmt::format("Ipopt returned {}", StatusName(status));
  if (nlp->finalized() && problem.IsConstrained() && nlp->multipliers().allFinite()) {
    const int m_in = problem.NumInequalityConstraints();
    summary->inequality_multipliers = nlp->multipliers().head(m_in);
    summary->equality_multipliers = nlp->multipliers().tail(problem.NumEqualityConstraints());
    summary->multiplier_source = MultiplierSource::kBackend;
  }
  if (evaluator.failed() && evaluator.last_finite_x().size() == x->size()) {
    *x = evaluator.last_finite_x();
  }
  if (evaluator.ReportStop(summary)) {
    summary->multiplier_source = MultiplierSource::kNone;
    return;
  }
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      summary->termination = TerminationType::kConvergence;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      summary->termination = TerminationType::kInfeasible;
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      summary->termination = TerminationType::kMaxIterations;
      break;
    case Ipopt::Maximum_CpuTime_Exceeded:
      summary->termination = TerminationType::kTimeLimit;
      break;
    case Ipopt::Invalid_Number_Detected:
      summary->termination = TerminationType::kNumericalFailure;
      break;
    default:
      summary->termination = TerminationType::kFailure;
      break;
  }
  if (summary->termination != TerminationType::kConvergence) {
    summary->multiplier_source = MultiplierSource::kNone;
  }
}

}  // namespace

std::unique_ptr<Minimizer> MakeIpopt(BackendDescription description) {
  return std::make_unique<IpoptMinimizer>(std::move(description));
}

}  // namespace rlsf::solvers::internal
