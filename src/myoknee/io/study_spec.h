// A study: subjects (model, EMG map, body weight, calibration trials), their trials (files, the
// in vivo reference and its alignment) and the model variants to run on them, each a named set of
// settings (docs/file-formats.md, "Study file"). Plain structs, filled by io::readStudyFile (as
// model/spec.h is by io::readOsim); every path is absolute (resolved against the study's root when
// read). study/ works on them (study/study_spec.h names them in its namespace and checks what
// needs the solvers before any run computes).
#pragma once

#include "myoknee/io/comak_settings.h"

#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace myoknee::io {

/// The solver a variant runs.
enum class Solver {
  StaticOptimization,  ///< solve/static_optimization.h (the 1-DoF SO of the seed)
  EmgAssisted,         ///< solve/emg_assisted.h (CEINMS's EMG-assisted, uncalibrated unless the model is)
  Comak,               ///< solve/comak.h (12-DoF; emg_weight > 0: EMG-assisted COMAK)
};
const char* toString(Solver s);

/// One model variant: a named set of settings. Every setting is kept as written (`settings`, for
/// reports) and read into the typed fields below by the reader, which rejects unknown names.
struct VariantSpec {
  std::string name;
  Solver solver = Solver::StaticOptimization;
  /// Which of the subject's models it runs on: "" = the subject's default model, else the name of
  /// one of its <model name=…> (e.g. a calibrated model, when calibration writes one).
  std::string model;
  double lowpass = 6;                           ///< coordinates' low-pass [Hz] (negative: none)
  bool volumeWeighted = false;                  ///< SO: Σ(Fmax·l0/mean)a² (COMAK: its own V̂, default on)
  std::string convention = "opensim33";         ///< SO muscle force per activation: opensim33 | tendon
  std::vector<std::string> coordinates;         ///< EMG-assisted tracked / COMAK primary coordinates (empty: the solver's default)
  /// EMG-assisted: prescribed, folded onto secondaryDriver. COMAK: the coordinates it solves, each
  /// "name" or "name:max_change" (empty: the solver's default, the knee's 11).
  std::vector<std::string> secondaryCoordinates;
  std::string secondaryDriver;
  /// COMAK: the knee whose names the defaults take ("left"/"right"; "": the model's 12-DoF knee).
  std::string side;
  double emgWeight = 0;                         ///< COMAK β (> 0: EMG-assisted COMAK)
  double electromechanicalDelay = 0.015;        ///< [s] applied to the EMG (CEINMS's emDelay)
  int maxIterations = 0;                        ///< EMG-assisted / COMAK: SQP iterations per frame (0: the solver's default)
  bool warmStart = true;                        ///< SO: start each frame's QP from the previous frame's active bounds
  std::string mode = "assisted";                ///< EMG-assisted: assisted | hybrid (solve/emg_assisted.h)
  double alpha = 1, beta = 5, gamma = 10;       ///< EMG-assisted weights: torque error, Σe², EMG tracking (CEINMS's)
  /// COMAK: set when written (over a COMAKTool settings file's value; unset: the file's, else the
  /// solver's default, solve/comak.h).
  std::optional<double> contactEnergyWeight, reserveWeight, udotTolerance;
  std::optional<bool> settle, lineSearch;
  double comakStep = 0;                         ///< COMAK: time between frames [s] (0: every coordinate row)
  /// On the subject's calibrated muscles (study/subject_calibration.h: calibrated once per subject
  /// on its calibration trials, before its runs). EMG-assisted: the 1-DoF calibration; COMAK: the
  /// calibration iterated with the 12-DoF knee's secondary kinematics (F0·s, l0, lts, and with
  /// activation dynamics each muscle's c1, c2, A).
  bool calibrated = false;
  /// The muscle model (muscle_model): "default", each solver's own (SO: `convention`; EMG-assisted:
  /// CEINMS's equilibrium-elastic tendon with passive fibre force and damping; COMAK: `muscle_force`),
  /// or "seed", the seed's for all three (its §2.2.1): rigid tendon, Millard's force–length–velocity,
  /// no passive fibre force — SO: convention "tendon"; EMG-assisted: EmgAssistedMuscleForce::
  /// RigidTendon; COMAK: muscle_force "rigid_tendon" without passive force — with activation
  /// dynamics on unless activation_dynamics is written (SO has none).
  std::string muscleModel = "default";
  /// EMG-assisted and COMAK: excitations → activations by CEINMS's filter and shape (false: a = e).
  /// The reader resolves it (defaultActivationDynamics when not written).
  bool activationDynamics = false;
  double c1 = -0.5, c2 = -0.5, shapeFactor = -1;  ///< activation dynamics (CEINMS's defaults)
  /// COMAK muscle force per activation: "max_isometric" (a·F0, OpenSim JAM) or "rigid_tendon"
  /// (a·F0·fL·fV·cos α, the seed's; passiveMuscleForce adds F0·fPE·cos α).
  std::string muscleForce = "max_isometric";
  bool passiveMuscleForce = false;
  /// COMAK: an OpenSim JAM COMAKTool settings file (comak_settings; "" = none) and what was read
  /// from it. Its solver settings, lowpass_filter_frequency, time_step and (for a subject without
  /// reserves) force_set_file apply to the variant's runs, mapped by solve::mapComakToolSettings
  /// (checked before the study runs: study::checkStudySettings); an attribute written beside it
  /// wins over the file's value (lowpass, coordinates, step, emg_weight, activation_dynamics, c1,
  /// c2, shape_factor, muscle_force). The reader resolves emgWeight (the
  /// file's is_emg_assisted: 1) and activationDynamics (use_activation_dynamics) so that they hold
  /// the values run; the run resolves the others (study/trial_run.h). Its per-trial entries (files,
  /// window, results folder) are not used and are named in each run's warnings.
  std::string comakSettings;
  std::shared_ptr<const ComakToolSettings> comakTool;
  std::map<std::string, std::string> settings;  ///< every attribute as written
  bool written(const std::string& attribute) const { return settings.count(attribute) > 0; }
  bool usesEmg() const { return solver == Solver::EmgAssisted || (solver == Solver::Comak && emgWeight > 0); }
};

/// Whether a variant runs with activation dynamics when activation_dynamics is not written: on for
/// EMG-assisted (CEINMS's) and for muscle_model="seed" (the seed's model has them), else
/// `otherwise` (COMAK: off, or its settings file's use_activation_dynamics; SO: none).
inline bool defaultActivationDynamics(Solver solver, const std::string& muscleModel, bool otherwise) {
  if (solver == Solver::StaticOptimization) return false;
  return solver == Solver::EmgAssisted || muscleModel == "seed" || otherwise;
}

/// The in vivo knee contact force of a trial (e.g. eTibia) and how it is aligned to the estimate.
struct ContactReferenceSpec {
  std::string file;
  std::string alignment = "percent";  ///< percent (0 % = first frame, 100 % = last) or time
  std::string total = "F_total", medial = "F_medial", lateral = "F_lateral";  ///< its columns ("" = absent)
};

struct TrialSpec {
  std::string name;
  std::string coordinates;                 ///< .mot/.sto ("" with a c3d: IK of its markers)
  /// A .c3d holding the whole trial, in place of coordinates, external_loads/grf and a .c3d emg:
  /// IK of its markers (every model marker the file has, weight 1, or ikTasks), its force plates
  /// applied to the feet they load (from the COP and the foot markers, or plateFeet), EMG from its
  /// analog channels and the window from its events; t = 0 at its first frame.
  std::string c3d;
  std::string c3dRotation = "none";        ///< lab → OpenSim axes (io::parseAxisRotation, e.g. "-x,z,y")
  std::string ikTasks;                     ///< OpenSim IKTaskSet .xml (optional)
  std::vector<std::pair<int, std::string>> plateFeet;  ///< plate (from 1) → left | right | none
  std::string leftFootBody = "calcn_l", rightFootBody = "calcn_r";
  std::string externalLoads, grf;          ///< ExternalLoads .xml and (optional) its data file
  /// EMG: a .sto of envelopes (normalised, one column per channel) or a .c3d (raw analog
  /// channels, processed by signal::calcExcitations); "" = none.
  std::string emg;
  /// .c3d EMG only: the c3d frame at t = 0 of the coordinates (e.g. the trc's OrigDataStartFrame).
  int c3dFrameAtZero = -1;
  /// The window of the side of the subject's knee_joint: "stance" (foot strike to foot off) or
  /// "cycle" (foot strike to the next); "" = start/end. From the .c3d's gait events (c3d or a .c3d
  /// emg), else from the force plates of external_loads (mechanics/gait_events.h: the plates
  /// applied to leftFootBody/rightFootBody, windowThreshold, windowMinDuration).
  std::string window;
  int windowIndex = 1;  ///< the windowIndex-th such window within the coordinates (from 1)
  double windowAt = std::numeric_limits<double>::quiet_NaN();  ///< or (finite) the one containing this time [s]
  double windowThreshold = 15;      ///< [N] plates: vertical force of a loaded foot
  double windowMinDuration = 0.02;  ///< [s] plates: how long a crossing must persist
  double start = -std::numeric_limits<double>::infinity();  ///< window (default: the coordinates' range)
  double end = std::numeric_limits<double>::infinity();
  bool hasContactReference = false;
  ContactReferenceSpec contactReference;
};

struct SubjectSpec {
  std::string name;
  std::string model;                          ///< the default model (.osim)
  std::map<std::string, std::string> models;  ///< other models by name (e.g. calibrated)
  /// A model's own reserves (e.g. a 1-DoF knee's, without the removed coordinates'), in place of
  /// `reserves` for the variants on it; by model name.
  std::map<std::string, std::string> modelReserves;
  std::string reserves;                       ///< optional ForceSet .xml of reserve actuators
  std::string emgMap;                         ///< EMG channel → muscle map (.csv)
  double bodyWeight = 0;                      ///< [N]
  std::string kneeJoint;                      ///< the knee whose contact force is scored (e.g. walker_knee_l)
  /// COMAK: the knee's contact force(s) in the model: one (regions split it) or two (medial, lateral).
  std::vector<std::string> tibiofemoralContact;
  std::vector<std::string> momentCoordinates; ///< coordinates whose moments are scored (empty: the solver's)
  std::vector<std::string> variants;          ///< variants run on this subject (empty: all)
  std::vector<std::string> calibrationTrials; ///< for calibrated variants: names of its trials
  std::vector<std::string> calibrationDofs;   ///< calibrated coordinates (empty: momentCoordinates)
  long calibrationEvaluations = 0;            ///< SA evaluation budget (0: CEINMS's 200000)
  /// φ, ϕ of the seed's Eq. 1 [1/N]: weights of the peak medial and lateral contact force.
  double calibrationMedialWeight = 0.05, calibrationLateralWeight = 0.05;
  /// COMAK (12-DoF) calibration loop: at most this many calibrations, until every calibrated value
  /// and muscle force changes by less than calibrationTolerance (relative) from the previous one.
  int calibrationIterations = 8;
  double calibrationTolerance = 0.05;
  /// The loop's calibrations after the first add a proximal term (calibrate/calibration.h) centred
  /// on the previous optimum, with weight calibrationProximalWeight × the previous objective: moving
  /// one coordinate across its whole range costs that fraction of the objective (0: no term). On
  /// dm-bouncy 0.1 converges in 6 iterations, 0.01 and 0 do not in 3 (docs/validation.md).
  double calibrationProximalWeight = 0.1;
  /// COMAK (12-DoF) calibration: the <Model> whose knee joint reaction gives the contact terms of
  /// Eq. 1 (e.g. the 1-DoF knee of couple-knee, whose quadriceps reach the tibia along the patellar
  /// tendon), at the loop's kinematics; empty: the calibrated model's own knee reaction.
  std::string calibrationContactModel;
  std::vector<TrialSpec> trials;
};

struct StudySpec {
  std::string name;
  std::string source;  ///< the study file
  std::string root;    ///< folder relative paths were resolved against
  std::vector<VariantSpec> variants;
  std::vector<SubjectSpec> subjects;
  const VariantSpec& variant(const std::string& name) const;
};

}  // namespace myoknee::io
