#include "myoknee/solve/ipopt_qp.h"

// Simbody's library also exports IPOPT's C symbols: use IPOPT's C++ interface only.
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

namespace myoknee::solve {

namespace {

using Ipopt::Index;
using Ipopt::Number;

/// The QP as an IPOPT TNLP: dense Jacobian of A, dense lower triangle of H.
class QPProgram : public Ipopt::TNLP {
 public:
  QPProgram(const QPProblem& p, QPResult& out) : p_(p), out_(out) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnzJac, Index& nnzHess, IndexStyleEnum& style) override {
    n = static_cast<Index>(p_.g.size());
    m = static_cast<Index>(p_.b.size());
    nnzJac = n * m;
    nnzHess = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = std::isfinite(p_.lower[i]) ? p_.lower[i] : -1e20;
      xu[i] = std::isfinite(p_.upper[i]) ? p_.upper[i] : 1e20;
    }
    for (Index j = 0; j < m; ++j) gl[j] = gu[j] = p_.b[j];
    return true;
  }
  bool get_starting_point(Index n, bool initX, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) {
      const double lo = std::isfinite(p_.lower[i]) ? p_.lower[i] : -1.0, hi = std::isfinite(p_.upper[i]) ? p_.upper[i] : 1.0;
      x[i] = 0.5 * (lo + hi);
    }
    return initX;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    Eigen::Map<const Eigen::VectorXd> v(x, n);
    f = 0.5 * v.dot(p_.H * v) + p_.g.dot(v);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(g, n) = p_.H * v + p_.g;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    Eigen::Map<const Eigen::VectorXd> v(x, n);
    Eigen::Map<Eigen::VectorXd>(g, m) = p_.A * v;
    return true;
  }
  bool eval_jac_g(Index n, const Number*, bool, Index m, Index, Index* iRow, Index* jCol, Number* values) override {
    Index k = 0;
    for (Index j = 0; j < m; ++j)
      for (Index i = 0; i < n; ++i, ++k) {
        if (values) values[k] = p_.A(j, i);
        else { iRow[k] = j; jCol[k] = i; }
      }
    return true;
  }
  bool eval_h(Index n, const Number*, bool, Number objFactor, Index, const Number*, bool, Index, Index* iRow,
              Index* jCol, Number* values) override {
    Index k = 0;
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j <= i; ++j, ++k) {
        if (values) values[k] = objFactor * p_.H(i, j);
        else { iRow[k] = i; jCol[k] = j; }
      }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    out_.objective = obj;
    out_.status = status == Ipopt::SUCCESS ? QPStatus::Optimal : QPStatus::IterationLimit;
  }

 private:
  const QPProblem& p_;
  QPResult& out_;
};

}  // namespace

QPResult solveQPWithIpopt(const QPProblem& p, double tol) {
  QPResult out;
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new QPProgram(p, out);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", tol);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    out.status = QPStatus::IterationLimit;
    return out;
  }
  app->OptimizeTNLP(nlp);
  return out;
}

}  // namespace myoknee::solve
