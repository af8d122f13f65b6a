// COMAK's output tables, as OpenSim JAM's COMAKTool names its files: the convergence report
// (_convergence.sto, with the errors split by kind), the optimised actuators' activations and
// forces (_activation.sto, _force.sto) and the solved coordinates (_values.sto).
#pragma once

#include "myoknee/model/model.h"
#include "myoknee/solve/comak.h"
#include "myoknee/table.h"

namespace myoknee::solve {

/// COMAK's _convergence.sto, with the errors split by kind: per frame converged, iterations, the
/// largest ü error (all rows, primary, secondary), the residuals, the last step, status and attempts.
Table comakConvergenceTable(const ComakResult& result);

/// The optimised actuators' activations (muscles' a, then reserve controls) or forces [N, N·m] as
/// COMAK's _activation.sto / _force.sto name them (/forceset/<name>).
Table comakActuatorTable(const model::Model& model, const ComakResult& result, bool forces);

/// The solution's coordinates as COMAK's _values.sto: every model coordinate by its bare name,
/// rotational ones in degrees under OpenSim 4's rule (inDegrees=yes, io/degrees_rule.h), at the solved frames.
Table comakValuesTable(const model::Model& model, const ComakResult& result);

}  // namespace myoknee::solve
