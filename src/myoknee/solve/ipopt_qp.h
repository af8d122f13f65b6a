// The same quadratic programs solved by IPOPT (interior point), as an independent reference for
// the active-set solver and as the general back end where problems are not QPs.
#pragma once

#include "myoknee/solve/qp.h"

namespace myoknee::solve {

/// Solves a QPProblem with IPOPT (exact Hessian, bound_relax_factor 0 so bounds hold exactly,
/// tolerance `tol`). status is Optimal when IPOPT reports success; multipliers are not filled.
QPResult solveQPWithIpopt(const QPProblem& p, double tol = 1e-10);

}  // namespace myoknee::solve
