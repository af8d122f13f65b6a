// OpenSim JAM's COMAKTool settings (io::ComakToolSettings, as read from a comak_settings.xml) as a
// COMAK run of myoknee: the solver's settings (solve::ComakSettings) and what the settings say about
// the trial's frames, filtering and reserves. The one mapping `myoknee comak --settings` and a
// study's comak_settings variants share (docs/file-formats.md, "Study file"; docs/cli.md, "comak").
#pragma once

#include "myoknee/io/comak_settings.h"
#include "myoknee/solve/comak.h"

#include <string>

namespace myoknee::solve {

/// A COMAKTool settings file mapped onto myoknee's COMAK. The files, the window and the results
/// folder (model_file, coordinates_file, external_loads_file, start_time, stop_time,
/// results_directory, results_prefix) stay in io::ComakToolSettings: they belong to one invocation.
struct ComakToolRun {
  /// primary_coordinates, COMAKSecondaryCoordinateSet (names, max_change), settle, max_iterations,
  /// udot_tolerance, contact_energy_weight, non_muscle_actuator_weight (ω), use_muscle_physiology
  /// (rigid-tendon force), COMAKCostFunctionParameterSet, use_activation_dynamics (and activation_c1,
  /// activation_c2, activation_shape_factor), is_emg_assisted (β = 1); the rest as ComakSettings' defaults.
  ComakSettings solver;
  double lowpassCutoff = -1;  ///< lowpass_filter_frequency [Hz] (−1: no filter)
  double timeStep = -1;       ///< time_step [s] (−1: every row of the coordinates)
  std::string reserves;       ///< force_set_file, resolved against the settings file ("": none)
};

/// Maps `settings` onto a COMAK run. Throws InputError naming the settings file for a
/// replace_force_set of true with a force_set_file (replacing the model's forces is not supported).
ComakToolRun mapComakToolSettings(const io::ComakToolSettings& settings);

}  // namespace myoknee::solve
