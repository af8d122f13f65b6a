#include "myoknee/solve/solve_status.h"

namespace myoknee::solve {

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::Converged: return "converged";
    case SolveStatus::IterationLimit: return "iteration limit";
    case SolveStatus::LineSearchFailed: return "line search failed";
    case SolveStatus::QPFailed: return "QP failed";
  }
  return "?";
}

const char* solveStatusCodes() { return "0 converged, 1 iteration limit, 2 line search failed, 3 QP failed"; }

SolveStatus solveStatus(QPStatus qp) {
  switch (qp) {
    case QPStatus::Optimal: return SolveStatus::Converged;
    case QPStatus::IterationLimit: return SolveStatus::IterationLimit;
    case QPStatus::Infeasible:
    case QPStatus::NotPositiveDefinite: return SolveStatus::QPFailed;
  }
  return SolveStatus::QPFailed;
}

}  // namespace myoknee::solve
