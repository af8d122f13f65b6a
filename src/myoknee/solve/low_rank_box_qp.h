// A strictly convex QP with a low-rank coupling, box bounds and separable kinks:
//
//   minimise  α·‖c − M·x‖² + Σ_k [½·D_k·x_k² + g_k·x_k + γ_k·|x_k − t_k|]   over  l ≤ x ≤ u,
//
// M: m × n with m small (the DoFs of a frame), D_k > 0, γ_k ≥ 0, α > 0. The local model of the
// EMG-assisted frame (emg_assisted_frame.h) is this problem: M = R·diag(dF/de), the torque error
// coupling the muscles, everything else per muscle.
//
// Solved through its dual in m variables. With z = M·x and multipliers λ ∈ ℝ^m,
//   q(λ) = −λᵀc − ‖λ‖²/(4α) + Σ_k ψ_k((Mᵀλ)_k),   ψ_k(s) = min_{l_k ≤ x ≤ u_k} ½D_k x² + (g_k + s)x + γ_k|x − t_k|,
// is concave and continuously differentiable, ∇q = M·x(λ) − c − λ/(2α) with x_k(λ) the closed-form
// minimiser of ψ_k (a projected 1-D piecewise-linear formula). q is maximised by Newton's method
// on the piecewise-quadratic q (the Hessian −I/(2α) − Σ_{x_k interior, off the kink} M_k M_kᵀ/D_k
// is negative definite) with an exact line search (q is piecewise quadratic along a line); at the
// maximiser x(λ) is the unique primal solution. Each iteration costs O(n·m²) plus O(n) per line
// search step; nothing is allocated after construction.
#pragma once

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include <vector>

namespace myoknee::solve {

struct LowRankBoxQPProblem {
  LowRankBoxQPProblem(int n, int m);
  double alpha = 1;
  Eigen::MatrixXd M;  ///< m × n
  Eigen::VectorXd c;  ///< m
  Eigen::VectorXd D, g, lower, upper, target, gamma;  ///< n each (gamma 0: no kink)
};

struct LowRankBoxQPResult {
  bool converged = false;
  int iterations = 0;
  double objective = 0;     ///< the primal objective at x, α‖c − Mx‖² included
  double residual = 0;      ///< ‖∇q‖∞ at the end: ‖M·x − z‖∞, z = c + λ/(2α) [units of c]
  double scale = 1;         ///< the magnitude the residual is relative to: max(1 + ‖c‖∞ + ‖λ‖∞/(2α), max_i Σ_k |M_ik·x_k|)
};

class LowRankBoxQP {
 public:
  LowRankBoxQP(int n, int m);
  /// Solves from the multipliers of the previous solve (a warm start; zero at first), leaving the
  /// solution in x (n). Converged when ‖∇q‖∞ ≤ tolerance·scale (result's `scale`), or when it is
  /// below 1e-7·scale and stops halving (round-off's floor for an ill-conditioned dual).
  const LowRankBoxQPResult& solve(const LowRankBoxQPProblem& p, Eigen::VectorXd& x, double tolerance = 1e-12, int maxIterations = 100);
  void resetMultipliers() { lambda_.setZero(); }
  const Eigen::VectorXd& multipliers() const { return lambda_; }

 private:
  /// x(λ) and q(λ); flags the coordinates where x is smooth in λ (interior, off the kink).
  double evaluate(const LowRankBoxQPProblem& p, const Eigen::VectorXd& lambda, Eigen::VectorXd& x);
  /// The slope of q along the current direction at λ + t·Δ (evaluate() at λ first).
  double slopeAlong(const LowRankBoxQPProblem& p, double t) const;
  int n_, m_;
  Eigen::VectorXd lambda_, previousLambda_, s_, gradient_, step_, d_;
  double noiseTolerance_ = 1e-7;  ///< relative residual below which a stalled Newton counts as converged
  double constantSlope_ = 0;
  Eigen::MatrixXd hessian_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  std::vector<char> smooth_;
  LowRankBoxQPResult result_;
};

}  // namespace myoknee::solve
