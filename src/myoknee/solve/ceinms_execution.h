// CEINMS's execution (`CEINMS -S setup.xml`) from CEINMS users' own files (../shared/specs/
// ceinms.md §6, §8): the subject XML, the excitation generator, the execution XML and one trial's
// inputData (lmt, moment arms per DoF, EMG, external torques), so that a CEINMS user can switch
// and the two tools can be compared on the same problem.
//
// Muscles are the subject's MTUs, DoFs the subject's DoFs (CEINMS's objective sums over all of
// them, not normalised). The trial is prepared as the calibration prepares it
// (muscle::makeCeinmsOpenLoopTrial: columns by name, each lmt frame paired with its EMG sample
// after the electromechanical delay; the activation filter runs over the EMG up to the first
// frame, then steps once per frame), the MTUs' parameters and curves by the same mapping
// (muscle/ceinms_subject.h).
//   openLoop: every MTU driven by its EMG (muscle/open_loop.h), fibre velocity offline (the
//             whole trial's spline) or online (the spline through the last 15 frames).
//   hybrid:   per frame, the MTUs of adjustMTUs (tracked against their EMG, γ) and synthMTUs
//             (predicted) are optimised, the others keep their EMG, minimising
//             α·Σ_k (τ_ID,k − τ_k)² + β·Σ e² + γ·Σ_adjust |e − ẽ| (solve/emg_assisted_frame.h).
//             CEINMS solves each frame by simulated annealing; we solve the same objective with
//             the SQP (converged to its first-order point; the SA cross-check is in the tests).
//             Stiff tendon: the online fibre velocity; equilibrium-elastic: the backward difference.
#pragma once

#include "myoknee/io/ceinms.h"
#include "myoknee/io/ceinms_calibration.h"
#include "myoknee/solve/emg_assisted.h"

#include <string>
#include <vector>

namespace myoknee::solve {

struct CeinmsExecutionResult {
  /// muscles: the subject's MTUs; coordinates: its DoFs; excitation: what drove each MTU
  /// (openLoop: the generator's excitation, clamped to [0, 1]; hybrid: the optimised or fixed
  /// one); torque and inverseDynamics: DoFs as columns; frames: hybrid's per-frame reports
  /// (openLoop: none).
  EmgAssistedResult run;
  Table normFibreLength, normFibreVelocity, pennation;  ///< l̃ = lm/l0, ṽ, φ [rad], as CEINMS writes them
  bool hybrid = false;
};

/// Runs one execution. Throws InputError (file, element, what) for an MTU of synthMTUs or
/// adjustMTUs that is not in the subject, an adjusted MTU without EMG, or any input the trial
/// preparation rejects; warnings (e.g. excitations outside [0, 1]) go to result.run.warnings.
CeinmsExecutionResult runCeinmsExecution(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                         const io::CeinmsExecution& execution, const io::CeinmsInputData& input,
                                         const std::string& trialName, const EmgAssistedSolverSettings& solver = {},
                                         const EmgAssistedObserver& observer = {});

}  // namespace myoknee::solve
