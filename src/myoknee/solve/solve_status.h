// The status of one frame's solve, one type for every per-frame solver (static optimisation,
// EMG-assisted, COMAK): what convergence.sto and the CLI's status files write as a number, the
// same number meaning the same thing whichever solver wrote it.
#pragma once

#include "myoknee/solve/qp.h"

namespace myoknee::solve {

enum class SolveStatus {
  Converged = 0,         ///< the solver's convergence test holds (SO: the QP is optimal)
  IterationLimit = 1,    ///< not converged: the iteration limit was reached
  LineSearchFailed = 2,  ///< not converged: no step along the search direction decreased the merit
  QPFailed = 3,          ///< not converged: the QP had no solution (infeasible bounds, Hessian not positive definite)
};

const char* toString(SolveStatus s);

/// The codes as output files state them: "0 converged, 1 iteration limit, 2 line search failed, 3 QP failed".
const char* solveStatusCodes();

/// A frame that is one QP (static optimisation): optimal → Converged, its iteration limit →
/// IterationLimit, infeasible or not positive definite → QPFailed (the QP's own status says which).
SolveStatus solveStatus(QPStatus qp);

}  // namespace myoknee::solve
