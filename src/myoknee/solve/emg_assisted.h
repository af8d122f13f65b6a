// The EMG-assisted and hybrid neural solutions of CEINMS over a trial (ceinms.md §6), on an
// OpenSim model, from the trial stage (mechanics/trial.h):
//   τ_ID on the tracked coordinates (couplers folded), lmt and moment arms (couplers folded, as
//   static optimisation), the delayed EMG ẽ_j(t − d) of the muscles with EMG;
//   per frame: solveEmgAssistedFrame (emg_assisted_frame.h), then the accepted excitations,
//   neural activations and fibre lengths become the history of the next frame.
// Tracked coordinates (default): the free coordinates, translations excluded, that a muscle with EMG spans
// (the joints of the legs the EMG covers; every muscle when there is no EMG), except the secondary
// coordinates of a 12-DoF knee (joints knee_r, pf_r other than knee_flex_r: their generalized
// forces are carried by ligaments and contact, which this solver does not model; fold them onto
// flexion with secondaryCoordinates/secondaryDriver, or use COMAK). Those left out are named in
// the result's warnings with the reason.
// Muscles: those that span a tracked coordinate (|r| > momentArmThreshold at some frame). Their
// CEINMS parameters are converted from the model's (muscle/ceinms_conversion.h), or taken from a
// calibrated subject (EmgAssistedSettings::calibratedSubject).
// Modes: assisted — every muscle is a variable, those with EMG start from and are penalised
// against it (γ), the others are synthesised; hybrid (Sartori et al. 2014) — muscles with EMG are
// fixed to it, the others are found by the same objective with γ unused (CEINMS's static-
// optimisation-like term α·torque error + β·Σe²).
#pragma once

#include "myoknee/io/ceinms.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/model/model.h"
#include "myoknee/solve/emg_assisted_frame.h"
#include "myoknee/table.h"

#include <functional>
#include <string>
#include <vector>

namespace myoknee::solve {

enum class EmgAssistedMode { Assisted, Hybrid };

struct EmgAssistedSettings {
  EmgAssistedMode mode = EmgAssistedMode::Assisted;
  EmgAssistedWeights weights;
  EmgAssistedSolverSettings solver;
  std::vector<std::string> coordinates;  ///< tracked coordinates (empty: the default above)
  /// How runEmgAssistedTrial prepares the trial (6 Hz low-pass; range; electromechanical delay).
  mechanics::TrialSettings trial;
  /// The muscle model: CEINMS's (equilibrium-elastic tendon, passive force and damping) or the
  /// seed's (RigidTendon: a·Fmax·fL·fV·cos α with the model's Millard curves, no parallel elastic
  /// element; emg_assisted_frame.h). Either takes the parameters below (F0·s, l0, lts, φ0, vmax).
  EmgAssistedMuscleForce muscleForce = EmgAssistedMuscleForce::Ceinms;
  bool activationDynamics = true;          ///< false: a = e (no filter, no shape)
  double c1 = -0.5, c2 = -0.5;            ///< activation filter (CEINMS initial guess)
  double shapeFactor = -1;                ///< exponential shape A (CEINMS range (−3, 0))
  double momentArmThreshold = 1e-4;       ///< [m] a muscle spans a coordinate above this
  /// Prescribed secondary coordinates (e.g. the 11 secondary knee coordinates of a 12-DoF knee)
  /// that move with `secondaryDriver` (e.g. knee_flex_r). Each is fitted over the frames by a
  /// least-squares cubic q_s(q_driver); the driver's moment arms and ID moment then include the
  /// coupled motion, r + Σ_s r_s·dq_s/dq and τ + Σ_s τ_s·dq_s/dq (virtual work, as couplers are
  /// folded), so muscles that act through a secondary body (the vasti on the patella) count.
  std::vector<std::string> secondaryCoordinates;
  std::string secondaryDriver;
  /// A calibrated subject (io::readCeinmsSubject of what `myoknee calibrate` or CEINMS writes)
  /// whose MTUs replace, by name, the model's conversion and the c1, c2, A above: each listed
  /// muscle takes all its CEINMS parameters from it by CEINMS's rules (muscle/ceinms_subject.h:
  /// F0, l0, lts, φ0, vmax, strength coefficient, c1, c2, A; damping, else mtuDefault's;
  /// mtuDefault's percentageChange). No MTUs: the model's muscles as converted.
  io::CeinmsSubject calibratedSubject;
};

struct EmgAssistedFrameRecord {
  double time = 0;
  EmgAssistedFrameReport report;
};

struct EmgAssistedResult {
  std::vector<std::string> coordinates;  ///< tracked, in model order
  std::vector<std::string> muscles;      ///< solved muscles, model order
  std::vector<char> hasEmg;              ///< per solved muscle
  Table excitation, activation, force, fibreLength, fibreVelocity;  ///< columns: muscles
  Table emgTarget;                   ///< ẽ(t − d) of the muscles with EMG
  Table torque, inverseDynamics;     ///< model and ID moments on the tracked coordinates
  std::vector<EmgAssistedFrameRecord> frames;
  std::vector<std::string> warnings;     ///< e.g. mapped muscles that span no tracked coordinate
  std::vector<double> secondaryFitRms;   ///< per secondary coordinate: RMS of its cubic fit (SI)
  int unconverged() const;
};

/// Called after each frame's solve, before its state becomes history: the SA cross-check uses it.
using EmgAssistedObserver = std::function<void(int frame, const EmgAssistedFrameInput&, const EmgAssistedFrameSolver&,
                                               const Eigen::VectorXd& excitation, const EmgAssistedFrameReport&)>;

/// The frames of one trial as the neural solution consumes them, whichever route prepared them
/// (solveEmgAssisted from an OpenSim trial; solveCeinmsExecution from CEINMS's own files). Solved
/// muscle j reads column `column[j]` of the frames × columns arrays; the caller keeps them alive.
struct EmgAssistedFrames {
  const std::vector<double>* time = nullptr;
  const Eigen::MatrixXd* tauId = nullptr;                   ///< frames × dofs [N·m or N]
  const std::vector<Eigen::MatrixXd>* momentArm = nullptr;  ///< per dof: frames × columns [m]
  const Eigen::MatrixXd* lmt = nullptr;                     ///< frames × columns [m]
  const Eigen::MatrixXd* emg = nullptr;                     ///< frames × columns: ẽ, read where the muscle has EMG
  std::vector<int> column;
  /// Stiff tendon: the fibre velocity of each solved muscle per frame (frames × muscles) [m/s];
  /// null: the equilibrium-elastic tendon.
  const Eigen::MatrixXd* stiffFibreVelocity = nullptr;
  /// The seed's rigid tendon (EmgAssistedMuscleForce::RigidTendon): per frame and solved muscle
  /// (frames × muscles) the force per activation Fmax·fL·fV·cos α [N], the fibre length [m] and
  /// velocity [m/s]; null: the CEINMS muscle.
  const Eigen::MatrixXd* rigidForcePerActivation = nullptr;
  const Eigen::MatrixXd* rigidFibreLength = nullptr;
  const Eigen::MatrixXd* rigidFibreVelocity = nullptr;
  /// Per solved muscle, the activation filter's state before the first frame (CEINMS runs it over
  /// the EMG before the first kinematic frame); empty: the filter at rest at the first frame's excitation.
  std::vector<muscle::NeuralState> startNeural;
};

/// The frame loop shared by both routes: per frame, fill `in` from `frames`, solve, record into
/// `out` (its tables and `frames` sized by the caller, `hasEmg` set), push the accepted state as
/// history. `in.free` and `in.tracked` say which muscles are optimised and tracked, and
/// `in.activationDynamics` whether a = e; the tendon and muscle force follow from `frames`.
void solveEmgAssistedFrames(const muscle::CeinmsCurves& curves, const std::vector<EmgAssistedMuscle>& muscles,
                            const EmgAssistedFrames& frames, const EmgAssistedWeights& weights,
                            const EmgAssistedSolverSettings& solver, EmgAssistedFrameInput& in, EmgAssistedResult& out,
                            const EmgAssistedObserver& observer = {});

/// Runs the neural solution on a prepared trial (inverse dynamics, muscle paths and EMG). Throws
/// InputError (no partial result) for an unknown or non-free tracked coordinate, or a bad
/// secondary coordinate or driver.
EmgAssistedResult solveEmgAssisted(const model::Model& model, const mechanics::Trial& trial, const EmgAssistedSettings& settings,
                                   const EmgAssistedObserver& observer = {});

/// prepareTrial(coordinates, loads, &excitations, settings.trial), then solveEmgAssisted.
/// `excitations`: time + one column per muscle with EMG (normalised, 0..1, e.g.
/// signal::calcExcitations). Throws InputError as prepareTrial and solveEmgAssisted do.
EmgAssistedResult runEmgAssistedTrial(const model::Model& model, const Table& coordinates,
                                      const mechanics::ExternalLoadSet* loads, const Table& excitations,
                                      const EmgAssistedSettings& settings, const EmgAssistedObserver& observer = {});

/// The muscle parameters of a solved set, for callers that evaluate frames themselves.
std::vector<EmgAssistedMuscle> makeEmgAssistedMuscles(const model::Model& model, const std::vector<std::string>& names,
                                                      const EmgAssistedSettings& settings);

}  // namespace myoknee::solve
