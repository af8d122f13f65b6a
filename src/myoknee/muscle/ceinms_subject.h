// A CEINMS subject XML (io::CeinmsSubject) as the muscle level takes it: the four curves and each
// MTU's parameters, by CEINMS's own rules for the subject's <mtuDefault> (../shared/specs/ceinms.md
// §3, §8). The one mapping the calibration (calibrate/ceinms_problem.h), CEINMS's execution
// (solve/ceinms_execution.h) and the OpenSim route's calibrated muscles (solve/emg_assisted.h) use:
//   F0, l0, lts, φ0 (radians, as read), vmax, s, c1, c2, A   the MTU's own values
//   damping dm           the MTU's <damping> when it gives one, else mtuDefault's (default 0.1)
//   percentageChange γ   mtuDefault's, for every MTU (CEINMS has no per-MTU γ; default 0.15)
// Not per MTU: the electromechanical delay (one global delay, the caller's) and the per-MTU
// <emDelay>, which CEINMS parses and ignores.
#pragma once

#include "myoknee/io/ceinms.h"
#include "myoknee/muscle/ceinms_muscle.h"
#include "myoknee/muscle/open_loop.h"

#include <string>

namespace myoknee::muscle {

/// The curves of the subject's mtuDefault (CEINMS's defaults for any it does not give). Throws
/// InputError for an unknown curve name or a curve CeinmsCurve rejects.
CeinmsCurves ceinmsSubjectCurves(const io::CeinmsSubject& subject);

/// The subject's DoF `name`. Throws InputError (subject, <dofSet>) when it has none of that name.
const io::CeinmsDofSpec& ceinmsSubjectDof(const io::CeinmsSubject& subject, const std::string& name);

/// One subject MTU's parameters and activation coefficients (rules above).
OpenLoopMtuParameters ceinmsMtuParameters(const io::CeinmsSubject& subject, const io::CeinmsMtuSpec& mtu);

}  // namespace myoknee::muscle
