// One variant spec, one adapter per solver. A VariantSpec (study/study_spec.h) is what configures
// every solver, whoever builds it: the study file's <Variant>, `myoknee run`'s flags, and the
// subcommands `so`, `emg-assisted` and `comak`, which fill a VariantSpec from their flags. Here it
// becomes each solver's settings (one mapping per solver), and the solver runs on one trial's
// inputs, read beforehand, with a result common to the three:
//
//   VariantSpec ─► staticOptimizationSettings | emgAssistedSettings | comakRunSettings
//   SolverInputs (model, coordinates, loads, EMG per muscle, window, calibrated muscles)
//     ─► runStaticOptimizationVariant | runEmgAssistedVariant | runComakVariant
//     ─► SolverRun: per-frame status (solve/solve_status.h), the estimates the scores take
//        (excitations, muscle moments and their target, the muscle forces of a joint reaction),
//        the solution tables, warnings, and the solver's own result for outputs of its own.
#pragma once

#include "myoknee/io/ceinms.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/model/model.h"
#include "myoknee/solve/comak.h"
#include "myoknee/solve/comak_tool_settings.h"
#include "myoknee/solve/emg_assisted.h"
#include "myoknee/solve/solve_status.h"
#include "myoknee/solve/static_optimization.h"
#include "myoknee/study/study_spec.h"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace myoknee::study {

/// What a variant's solver runs on, read and checked before anything is computed. Not owned.
struct SolverInputs {
  const model::Model* model = nullptr;
  const io::Table* coordinates = nullptr;
  const mechanics::ExternalLoadSet* loads = nullptr;  ///< null: no external loads
  /// Per-muscle EMG excitations (io::readMuscleExcitations); null: none. Required by a variant that
  /// uses EMG (VariantSpec::usesEmg).
  const io::Table* excitations = nullptr;
  double start = 0, end = 0;  ///< the analysed window [s]
  /// The subject's calibration (a CEINMS subject: its MTUs and defaults), for a calibrated variant
  /// (VariantSpec::calibrated).
  const io::CeinmsSubject* calibrated = nullptr;
  /// A COMAK variant's COMAKTool settings, as mapped (VariantSpec::comakTool); null: none.
  const solve::ComakToolRun* comakTool = nullptr;
  /// COMAK: called after each frame (progress on long runs); may be empty.
  solve::ComakProgress comakProgress;
};

/// One frame's convergence, whichever solver solved it.
struct SolverFrame {
  double time = 0;
  solve::SolveStatus status = solve::SolveStatus::IterationLimit;
  int iterations = 0;
};

/// What every solver returns to a run.
struct SolverRun {
  std::vector<SolverFrame> frames;
  /// Scored against the EMG, one column per muscle: the excitations where the solver has them
  /// (EMG-assisted; COMAK with activation dynamics), else the activations. Rows: the frames.
  io::Table excitation;
  /// The muscles' generalized forces and the inverse-dynamics target they meet (SO, EMG-assisted;
  /// empty for COMAK, whose moments are balanced with ligaments and contact).
  io::Table muscleMoment, momentTarget;
  /// SO and EMG-assisted: every model muscle's force (0 for a muscle not solved) and the actuators'
  /// (a joint reaction's input); empty for COMAK.
  io::Table muscleForces;
  /// The solution as written in a run's folder: solution_excitations/activations/forces(.sto),
  /// COMAK's solution_kinematics.sto.
  std::vector<std::pair<std::string, io::Table>> tables;
  std::vector<std::string> warnings;
  /// The solver's own result (one of the three is set), for outputs a subcommand writes itself.
  std::shared_ptr<const solve::StaticOptimizationResult> staticOptimization;
  std::shared_ptr<const solve::EmgAssistedResult> emgAssisted;
  std::shared_ptr<const solve::ComakResult> comak;
  int unconverged() const;
};

/// The static-optimisation settings of `variant` over [start, end]: low-pass, muscle force
/// convention, volume weighting, warm start.
solve::StaticOptimizationSettings staticOptimizationSettings(const VariantSpec& variant, double start, double end);

/// The EMG-assisted settings of `variant` over [start, end]: mode and weights, tracked and
/// prescribed secondary coordinates, low-pass, electromechanical delay, SQP iterations, and the
/// calibrated muscles of a calibrated variant. Throws InputError for a calibrated variant without them.
solve::EmgAssistedSettings emgAssistedSettings(const VariantSpec& variant, double start, double end,
                                               const io::CeinmsSubject* calibrated);

/// A COMAK run's frames and solver settings.
struct ComakRunSettings {
  mechanics::TrialSettings trial;
  solve::ComakSettings solver;
};

/// The COMAK settings of `variant` over [start, end]: those of its COMAKTool settings file (`tool`,
/// may be null), then every attribute written on the variant over them (VariantSpec::written);
/// frames every `step` seconds (else every coordinate row); the calibrated muscles' activation
/// dynamics for a calibrated variant with activation dynamics.
ComakRunSettings comakRunSettings(const VariantSpec& variant, const solve::ComakToolRun* tool, double start, double end,
                                  const io::CeinmsSubject* calibrated);

/// The adapters: the solver of each kind on `in` with `variant`'s settings. Throw InputError for
/// bad input (e.g. an EMG variant without EMG, coordinates the model lacks); numerical trouble is
/// per frame (SolverRun::frames).
SolverRun runStaticOptimizationVariant(const SolverInputs& in, const VariantSpec& variant);
SolverRun runEmgAssistedVariant(const SolverInputs& in, const VariantSpec& variant);
SolverRun runComakVariant(const SolverInputs& in, const VariantSpec& variant);

/// The adapter of `variant.solver`.
SolverRun runVariantSolver(const SolverInputs& in, const VariantSpec& variant);

}  // namespace myoknee::study
