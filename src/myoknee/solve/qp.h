// Dense convex quadratic programs with equality constraints and bounds, the per-frame problem of
// static optimisation and of COMAK's muscle subproblem:
//
//     minimise   ½ xᵀ H x + gᵀ x
//     subject to A x = b,   lower ≤ x ≤ upper          (H symmetric positive definite)
//
// Solved by the dual active-set method of Goldfarb & Idnani (1983, Math. Programming 27:1–33):
// start from the unconstrained minimum −H⁻¹g, add the equalities, then repeatedly add the most
// violated bound (dropping active bounds whose multiplier would turn negative) until every bound
// holds. Each iterate is the optimum of the problem restricted to its active set, so the method
// needs no feasible starting point. The factorisation J Jᵀ = H⁻¹, Jᵀ N = [R; 0] over the active
// constraint normals N is updated by Givens rotations when a constraint joins or leaves.
#pragma once

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include <limits>
#include <string>
#include <vector>

namespace myoknee::solve {

struct QPProblem {
  Eigen::MatrixXd H;       ///< n × n, symmetric positive definite
  Eigen::VectorXd g;       ///< n
  Eigen::MatrixXd A;       ///< m × n equality constraints (m may be 0)
  Eigen::VectorXd b;       ///< m
  Eigen::VectorXd lower;   ///< n; -infinity for none
  Eigen::VectorXd upper;   ///< n; +infinity for none
};

enum class QPStatus { Optimal, Infeasible, NotPositiveDefinite, IterationLimit };
std::string toString(QPStatus s);

struct QPResult {
  QPStatus status = QPStatus::IterationLimit;
  Eigen::VectorXd x;             ///< solution (n)
  Eigen::VectorXd lambda;        ///< equality multipliers (m): H x + g = Aᵀλ + μ_l − μ_u
  Eigen::VectorXd boundMultiplier;  ///< per variable: > 0 at an active lower bound, < 0 at an active upper bound
  double objective = 0;
  int iterations = 0;            ///< active-set changes (dual steps and drops; a warm start's set-up not counted)
  int warmBounds = 0;            ///< bounds taken from the previous solve (0 for a cold start)
  /// Largest violation of the KKT conditions at x (stationarity, equalities, bounds, sign of
  /// multipliers), in the units of the problem: the residual reported per frame.
  double kktResidual = 0;
};

/// How a solve starts. Cold: from the unconstrained minimum, adding the equalities and then the
/// most violated bound, one dual step each. Warm: the equalities and the bounds active at the
/// previous Optimal solve are put into the factorisation at once, the iterate and multipliers of
/// that working set are solved for directly (x = x₀ + J₁R u, RᵀR u = b_S − N_Sᵀx₀), bounds with
/// a negative multiplier are dropped until all are ≥ 0 (a dual-feasible start, as the method
/// needs), and the method goes on from there. The solution is the same as cold; frame after frame
/// the active set changes little, so few dual steps remain. Falls back to cold if the equalities
/// are dependent.
enum class QPStart { Cold, Warm };

/// Workspace: sized for a problem of n variables and m equalities; reused frame after frame.
class QPSolver {
 public:
  QPSolver(int n, int m);
  /// Solves the problem. Never throws for numerical trouble: the status and residual say what
  /// happened. The workspace is reused between solves; the iterations allocate nothing.
  const QPResult& solve(const QPProblem& p, int maxIterations = 500, QPStart start = QPStart::Cold);
  /// Bound constraints active at the last Optimal solution (ids m + i lower, m + n + i upper):
  /// the warm start of the next solve.
  const std::vector<int>& activeBounds() const { return warmBounds_; }

 private:
  int n_, m_;
  QPResult result_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd d_, z_, r_, u_, s_, work_, eqSign_, rowWork_;  // rowWork_: m (the equality residual)
  std::vector<int> active_;  ///< constraint ids: 0..m-1 equalities, m + i lower bound i, m + n + i upper bound i
  std::vector<int> warmBounds_;  ///< active bounds of the last Optimal solve

  void normal(const QPProblem& p, int id, Eigen::Ref<Eigen::VectorXd> out) const;
  double slack(const QPProblem& p, int id, const Eigen::VectorXd& x) const;
  void addToFactorisation();
  bool installWarmStart(const QPProblem& p, double tol);
  void dropFromFactorisation(int k);
  double kkt(const QPProblem& p);
};

}  // namespace myoknee::solve
