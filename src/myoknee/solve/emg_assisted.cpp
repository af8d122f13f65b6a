#include "myoknee/solve/emg_assisted.h"

#include "myoknee/error.h"
#include "myoknee/io/opensim_labels.h"
#include "myoknee/model/knee_side.h"
#include "myoknee/muscle/ceinms_conversion.h"
#include "myoknee/muscle/ceinms_subject.h"
#include "myoknee/muscle/millard_curves.h"
#include "myoknee/muscle/rigid_tendon.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace myoknee::solve {

namespace {


std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  return out;
}

bool isKneeSecondary(const model::Coordinate& c) {
  return model::isKneeSecondaryCoordinate(c, model::KneeSide::Right) || model::isKneeSecondaryCoordinate(c, model::KneeSide::Left);
}

/// Whether a force-applying muscle (with EMG, if `withEmg`) has |r| > threshold about free
/// coordinate c at some frame.
bool spannedByAMuscle(const model::Model& model, const mechanics::Trial& trial, model::CoordinateId c, double threshold,
                      bool withEmg = false) {
  const int col = trial.paths.coordinateColumn[static_cast<size_t>(c.value)];
  if (col < 0) return false;
  const Eigen::MatrixXd& r = trial.paths.momentArm[static_cast<size_t>(col)];
  for (size_t j = 0; j < model.muscles().size(); ++j) {
    if (withEmg && (trial.hasEmg.empty() || !trial.hasEmg[j])) continue;
    if (model.muscles()[j].appliesForce && r.col(static_cast<Eigen::Index>(j)).cwiseAbs().maxCoeff() > threshold) return true;
  }
  return false;
}

/// The tracked coordinates (model order): the settings' names, checked, or the default (header),
/// with a warning naming each free coordinate the default leaves out and why.
std::vector<model::CoordinateId> trackedCoordinates(const model::Model& model, const mechanics::Trial& trial,
                                                    const EmgAssistedSettings& s, std::vector<std::string>& warnings) {
  std::vector<model::CoordinateId> tracked;
  if (!s.coordinates.empty()) {
    for (const auto& name : s.coordinates) {
      const auto id = model.findCoordinate(name);
      if (!id) throw InputError(inputMessage("", "--coordinates-to-track " + name, "a coordinate of model " + model.name()));
      if (trial.freeRow[static_cast<size_t>(id->value)] < 0)
        throw InputError(inputMessage("", "--coordinates-to-track " + name, "a free coordinate (not locked, not coupler-dependent)"));
      tracked.push_back(*id);
    }
    std::sort(tracked.begin(), tracked.end(), [](auto a, auto b) { return a.value < b.value; });
    tracked.erase(std::unique(tracked.begin(), tracked.end()), tracked.end());
    return tracked;
  }
  std::vector<std::string> unspanned, noEmg, notRotational, secondary;
  const bool anyEmg = std::any_of(trial.hasEmg.begin(), trial.hasEmg.end(), [](char e) { return e != 0; });
  for (model::CoordinateId c : trial.freeCoordinates) {
    const model::Coordinate& coord = model.coordinate(c);
    const bool folded = std::find(s.secondaryCoordinates.begin(), s.secondaryCoordinates.end(), coord.name) != s.secondaryCoordinates.end();
    if (folded) continue;
    if (!spannedByAMuscle(model, trial, c, s.momentArmThreshold)) unspanned.push_back(coord.name);
    else if (isKneeSecondary(coord)) secondary.push_back(coord.name);
    else if (coord.motionType == model::MotionType::Translational) notRotational.push_back(coord.name);
    else if (anyEmg && !spannedByAMuscle(model, trial, c, s.momentArmThreshold, true)) noEmg.push_back(coord.name);
    else tracked.push_back(c);
  }
  if (!unspanned.empty())
    warnings.push_back("not tracked, no muscle spans them: " + joined(unspanned));
  if (!notRotational.empty())
    warnings.push_back("not tracked, translations (muscles do not carry these generalized forces): " + joined(notRotational));
  if (!noEmg.empty())
    warnings.push_back("not tracked, no muscle with EMG spans them (a leg or joint the EMG does not cover): " + joined(noEmg));
  if (!secondary.empty())
    warnings.push_back(fmt::format(
        "not tracked, secondary knee coordinates (ligaments and contact carry their generalized forces, which this solver "
        "does not model; fold them onto {} with --secondary-coordinates/--secondary-driver, or use comak): {}",
        model::onSide("knee_flex", model::findTwelveDofKneeSide(model).value_or(model::KneeSide::Right)), joined(secondary)));
  if (tracked.empty())
    throw InputError(inputMessage(model.spec().file, "", "a free coordinate that a muscle spans, to track (model " + model.name() + " has none)"));
  return tracked;
}

/// τ_ID and the moment arms (frames × all muscles) of the tracked coordinates.
void trackedMomentsAndArms(const mechanics::Trial& trial, const std::vector<model::CoordinateId>& tracked, Eigen::MatrixXd& tauId,
                           std::vector<Eigen::MatrixXd>& arm, Eigen::Index muscles) {
  tauId.resize(trial.frames(), static_cast<Eigen::Index>(tracked.size()));
  arm.clear();
  for (size_t r = 0; r < tracked.size(); ++r) {
    tauId.col(static_cast<Eigen::Index>(r)) = trial.freeGeneralizedForce.col(trial.freeRow[static_cast<size_t>(tracked[r].value)]);
    const int col = trial.paths.coordinateColumn[static_cast<size_t>(tracked[r].value)];
    arm.push_back(col < 0 ? Eigen::MatrixXd::Zero(trial.frames(), muscles) : trial.paths.momentArm[static_cast<size_t>(col)]);
  }
}

/// Folds prescribed secondary coordinates onto their driver (mechanics::SecondaryFold).
void foldSecondary(const model::Model& model, const EmgAssistedSettings& s, const mechanics::Trial& trial,
                   const std::vector<model::CoordinateId>& tracked, Eigen::MatrixXd& tauId, std::vector<Eigen::MatrixXd>& arm,
                   EmgAssistedResult& out) {
  const auto driver = model.findCoordinate(s.secondaryDriver);
  if (!driver) throw InputError(inputMessage("", "--secondary-driver " + s.secondaryDriver, "a coordinate of model " + model.name()));
  const auto it = std::find(tracked.begin(), tracked.end(), *driver);
  if (it == tracked.end())
    throw InputError(inputMessage("", "--secondary-driver " + s.secondaryDriver, "one of the tracked coordinates"));
  for (const std::string& name : s.secondaryCoordinates) {
    const auto sc = model.findCoordinate(name);
    if (sc && std::find(tracked.begin(), tracked.end(), *sc) != tracked.end())
      throw InputError(inputMessage("", "--secondary-coordinates " + name, "a coordinate that is not tracked"));
  }
  const mechanics::SecondaryFold fold = mechanics::fitSecondaryFold(model, trial, s.secondaryCoordinates, s.secondaryDriver, "--secondary-coordinates");
  const Eigen::Index row = it - tracked.begin();
  tauId.col(row) = mechanics::foldedGeneralizedForce(trial, fold);
  arm[static_cast<size_t>(row)] = mechanics::foldedMomentArm(trial, fold);
  out.secondaryFitRms = fold.fitRms;
}

/// The solved muscles (model indices): those that apply force and span a tracked coordinate.
std::vector<int> solvedMuscles(const model::Model& model, const mechanics::Trial& trial, const std::vector<Eigen::MatrixXd>& arm,
                               double threshold, EmgAssistedResult& out) {
  std::vector<int> modelIndex;
  for (size_t j = 0; j < model.muscles().size(); ++j) {
    bool spans = false;
    for (const auto& a : arm)
      if (model.muscles()[j].appliesForce && a.col(static_cast<Eigen::Index>(j)).cwiseAbs().maxCoeff() > threshold) spans = true;
    const bool emg = !trial.hasEmg.empty() && trial.hasEmg[j];
    if (spans) {
      modelIndex.push_back(static_cast<int>(j));
      out.muscles.push_back(model.muscles()[j].name);
      out.hasEmg.push_back(emg ? 1 : 0);
    } else if (emg) {
      out.warnings.push_back("muscle " + model.muscles()[j].name + " has EMG but spans no tracked coordinate: not solved");
    }
  }
  return modelIndex;
}

/// The result's tables over the trial's frames.
void makeTables(const model::Model& model, const mechanics::Trial& trial, const std::vector<model::CoordinateId>& tracked,
                const std::vector<int>& modelIndex, EmgAssistedResult& out) {
  std::vector<std::string> emgNames;
  for (size_t j = 0; j < modelIndex.size(); ++j)
    if (out.hasEmg[j]) emgNames.push_back(out.muscles[j]);
  out.emgTarget = makeTable(fmt::format("EMG excitations delayed by {} s", trial.electromechanicalDelay), emgNames, trial.time);
  for (size_t j = 0, t = 0; j < modelIndex.size(); ++j)
    if (out.hasEmg[j]) out.emgTarget.data.col(static_cast<Eigen::Index>(t++)) = trial.emg.col(modelIndex[j]);
  out.excitation = makeTable("EMG-assisted excitations", out.muscles, trial.time);
  out.activation = makeTable("EMG-assisted activations", out.muscles, trial.time);
  out.force = makeTable("EMG-assisted muscle forces", out.muscles, trial.time);
  out.fibreLength = makeTable("EMG-assisted fibre lengths", out.muscles, trial.time);
  out.fibreVelocity = makeTable("EMG-assisted fibre velocities", out.muscles, trial.time);
  std::vector<std::string> dofLabels;
  for (model::CoordinateId c : tracked) {
    out.coordinates.push_back(model.coordinate(c).name);
    dofLabels.push_back(io::generalizedForceLabel(model.coordinate(c).name, model.coordinate(c).motionType));
  }
  out.torque = makeTable("EMG-assisted joint moments", dofLabels, trial.time);
  out.inverseDynamics = makeTable("Inverse dynamics on the tracked coordinates", dofLabels, trial.time);
  out.frames.resize(trial.time.size());
}

/// The seed's rigid-tendon muscle of each solved muscle at each frame (frames × muscles): force per
/// activation, fibre length and velocity, from the path lengths and speeds, the model's Millard
/// curves and the solved muscle's parameters (F0·s, l0, lts, φ0, vmax: calibrated ones included).
struct RigidTendonFrames {
  Eigen::MatrixXd forcePerActivation, fibreLength, fibreVelocity;
};

RigidTendonFrames rigidTendonFrames(const model::Model& model, const mechanics::Trial& trial, const std::vector<int>& modelIndex,
                                    const std::vector<EmgAssistedMuscle>& muscles) {
  const Eigen::Index nf = trial.frames(), nm = static_cast<Eigen::Index>(muscles.size());
  RigidTendonFrames out{Eigen::MatrixXd(nf, nm), Eigen::MatrixXd(nf, nm), Eigen::MatrixXd(nf, nm)};
  for (Eigen::Index j = 0; j < nm; ++j) {
    const int mj = modelIndex[static_cast<size_t>(j)];
    const model::Muscle& mu = model.muscles()[static_cast<size_t>(mj)];
    const muscle::MillardCurves curves = muscle::buildMillardCurves(mu.curveParameters, mu.name);
    muscle::RigidTendonMuscle p = muscle::rigidTendonMuscle(mu);
    const muscle::CeinmsMtuParameters& c = muscles[static_cast<size_t>(j)].mtu;
    p.maxIsometricForce = c.maxIsometricForce * c.strengthCoefficient;
    p.optimalFibreLength = c.optimalFibreLength;
    p.tendonSlackLength = c.tendonSlackLength;
    p.pennationAngleAtOptimal = c.pennationAngleAtOptimal;
    p.maxContractionVelocity = c.maxContractionVelocity;
    for (Eigen::Index f = 0; f < nf; ++f) {
      const muscle::SeedMuscleForce m = muscle::seedMuscleForce(curves, p, 1.0, trial.paths.length(f, mj), trial.paths.lengtheningSpeed(f, mj));
      out.forcePerActivation(f, j) = m.perActivation;
      out.fibreLength(f, j) = m.state.fibreLength;
      out.fibreVelocity(f, j) = m.state.fibreVelocity;
    }
  }
  return out;
}

/// Which solved muscles are free and which tracked, by mode (header).
EmgAssistedFrameInput makeFrameInput(const EmgAssistedSettings& s, const EmgAssistedResult& out, int dofs) {
  const int nm = static_cast<int>(out.muscles.size());
  EmgAssistedFrameInput in(nm, dofs);
  for (int j = 0; j < nm; ++j) {
    const bool emg = out.hasEmg[static_cast<size_t>(j)] != 0;
    in.free[static_cast<size_t>(j)] = (s.mode == EmgAssistedMode::Assisted || !emg) ? 1 : 0;
    in.tracked[static_cast<size_t>(j)] = (s.mode == EmgAssistedMode::Assisted && emg) ? 1 : 0;
  }
  in.activationDynamics = s.activationDynamics;
  return in;
}

}  // namespace

int EmgAssistedResult::unconverged() const {
  int n = 0;
  for (const auto& f : frames) n += f.report.status == SolveStatus::Converged ? 0 : 1;
  return n;
}

std::vector<EmgAssistedMuscle> makeEmgAssistedMuscles(const model::Model& model, const std::vector<std::string>& names,
                                                      const EmgAssistedSettings& s) {
  std::vector<EmgAssistedMuscle> out;
  for (const auto& name : names)
    for (const model::Muscle& mu : model.muscles()) {
      if (mu.name != name) continue;
      EmgAssistedMuscle m;
      m.name = mu.name;
      m.mtu = muscle::ceinmsParametersFromOsim(mu);
      m.filter = muscle::makeActivationFilter(s.c1, s.c2, "activation filter");
      m.shapeFactor = s.shapeFactor;
      for (const io::CeinmsMtuSpec& c : s.calibratedSubject.mtus) {
        if (c.name != name) continue;
        const muscle::OpenLoopMtuParameters p = muscle::ceinmsMtuParameters(s.calibratedSubject, c);
        m.mtu = p.mtu;
        m.filter = muscle::makeActivationFilter(p.c1, p.c2, ("activation filter of " + name).c_str());
        m.shapeFactor = p.shapeFactor;
      }
      out.push_back(m);
    }
  return out;
}

EmgAssistedResult solveEmgAssisted(const model::Model& model, const mechanics::Trial& trial, const EmgAssistedSettings& settings,
                                   const EmgAssistedObserver& observer) {
  if (trial.freeGeneralizedForce.size() == 0 || trial.paths.length.size() == 0)
    throw std::logic_error("solveEmgAssisted: the trial needs inverse dynamics and muscle paths");
  EmgAssistedResult out;
  out.warnings = trial.warnings;
  std::string unknown;
  for (const io::CeinmsMtuSpec& c : settings.calibratedSubject.mtus) {
    bool found = false;
    for (const model::Muscle& mu : model.muscles()) found = found || mu.name == c.name;
    if (!found) unknown += (unknown.empty() ? "" : ", ") + c.name;
  }
  if (!unknown.empty()) out.warnings.push_back("calibrated subject: muscles that are not in the model, ignored: " + unknown);
  const std::vector<model::CoordinateId> tracked = trackedCoordinates(model, trial, settings, out.warnings);
  const int nd = static_cast<int>(tracked.size());
  Eigen::MatrixXd tauId;
  std::vector<Eigen::MatrixXd> arm;
  trackedMomentsAndArms(trial, tracked, tauId, arm, static_cast<Eigen::Index>(model.muscles().size()));
  if (!settings.secondaryCoordinates.empty()) foldSecondary(model, settings, trial, tracked, tauId, arm, out);
  const std::vector<int> modelIndex = solvedMuscles(model, trial, arm, settings.momentArmThreshold, out);
  makeTables(model, trial, tracked, modelIndex, out);
  out.inverseDynamics.data = tauId;

  const std::vector<EmgAssistedMuscle> muscles = makeEmgAssistedMuscles(model, out.muscles, settings);
  const muscle::CeinmsCurves curves = muscle::CeinmsCurves::defaults();
  EmgAssistedFrameInput in = makeFrameInput(settings, out, nd);
  EmgAssistedFrames frames;
  frames.time = &trial.time;
  frames.tauId = &tauId;
  frames.momentArm = &arm;
  frames.lmt = &trial.paths.length;
  frames.emg = &trial.emg;
  frames.column = modelIndex;
  RigidTendonFrames rigid;
  if (settings.muscleForce == EmgAssistedMuscleForce::RigidTendon) {
    rigid = rigidTendonFrames(model, trial, modelIndex, muscles);
    frames.rigidForcePerActivation = &rigid.forcePerActivation;
    frames.rigidFibreLength = &rigid.fibreLength;
    frames.rigidFibreVelocity = &rigid.fibreVelocity;
  }
  solveEmgAssistedFrames(curves, muscles, frames, settings.weights, settings.solver, in, out, observer);
  return out;
}

void solveEmgAssistedFrames(const muscle::CeinmsCurves& curves, const std::vector<EmgAssistedMuscle>& muscles,
                            const EmgAssistedFrames& fr, const EmgAssistedWeights& weights, const EmgAssistedSolverSettings& solverSettings,
                            EmgAssistedFrameInput& in, EmgAssistedResult& out, const EmgAssistedObserver& observer) {
  const int nm = static_cast<int>(muscles.size());
  const int nd = static_cast<int>(fr.tauId->cols());
  const int frames = static_cast<int>(fr.time->size());
  int nFree = 0, nTracked = 0;
  for (int j = 0; j < nm; ++j) nFree += in.free[static_cast<size_t>(j)], nTracked += in.tracked[static_cast<size_t>(j)];
  EmgAssistedFrameSolver solver(curves, muscles, nd, nFree, nTracked);
  in.stiffTendon = fr.stiffFibreVelocity != nullptr;
  in.muscleForce = fr.rigidForcePerActivation ? EmgAssistedMuscleForce::RigidTendon : EmgAssistedMuscleForce::Ceinms;
  const bool warmStart = !fr.startNeural.empty();
  if (warmStart) in.neural = fr.startNeural;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(nm);
  for (int f = 0; f < frames; ++f) {
    // The frame's inputs; EMG muscles start from their EMG, the others from the previous frame.
    in.tauId = fr.tauId->row(f).transpose();
    for (int r = 0; r < nd; ++r)
      for (int j = 0; j < nm; ++j) in.momentArm(r, j) = (*fr.momentArm)[static_cast<size_t>(r)](f, fr.column[static_cast<size_t>(j)]);
    for (int j = 0; j < nm; ++j) {
      const int mj = fr.column[static_cast<size_t>(j)];
      const bool emg = out.hasEmg[static_cast<size_t>(j)] != 0;
      in.lmt[j] = (*fr.lmt)(f, mj);
      in.emg[j] = emg ? (*fr.emg)(f, mj) : std::nan("");
      in.fixed[j] = emg ? (*fr.emg)(f, mj) : 0.0;
      if (emg) e[j] = (*fr.emg)(f, mj);
      if (in.stiffTendon) in.fibreVelocity[j] = (*fr.stiffFibreVelocity)(f, j);
      if (fr.rigidForcePerActivation) {
        in.forcePerActivation[j] = (*fr.rigidForcePerActivation)(f, j);
        in.rigidFibreLength[j] = (*fr.rigidFibreLength)(f, j);
        in.fibreVelocity[j] = (*fr.rigidFibreVelocity)(f, j);
      }
    }
    in.steadyStart = f == 0 && !warmStart;
    in.dt = f == 0 ? 0.0 : (*fr.time)[static_cast<size_t>(f)] - (*fr.time)[static_cast<size_t>(f - 1)];
    const EmgAssistedFrameReport rep = solver.solve(in, weights, solverSettings, e);
    if (observer) observer(f, in, solver, e, rep);
    out.frames[static_cast<size_t>(f)] = {(*fr.time)[static_cast<size_t>(f)], rep};
    // The accepted state becomes the history (first frame of a steady start: the filter at rest at u = e).
    const EmgAssistedEvaluation& ev = solver.evaluation();
    for (int j = 0; j < nm; ++j) {
      const EmgAssistedMuscleState& m = ev.muscle[static_cast<size_t>(j)];
      out.excitation.data(f, j) = m.excitation;
      out.activation.data(f, j) = m.activation;
      out.force.data(f, j) = m.force;
      out.fibreLength.data(f, j) = m.fibreLength;
      out.fibreVelocity.data(f, j) = m.fibreVelocity;
      muscle::NeuralState& s = in.neural[static_cast<size_t>(j)];
      if (f == 0 && !warmStart) s = {m.neural, m.neural, m.excitation, m.excitation, 3};
      else muscle::pushNeural(s, m.neural, m.excitation);
      in.previousFibreLength[j] = m.fibreLength;
    }
    out.torque.data.row(f) = ev.tau.transpose();
  }
}

EmgAssistedResult runEmgAssistedTrial(const model::Model& model, const Table& coordinates,
                                      const mechanics::ExternalLoadSet* loads, const Table& excitations,
                                      const EmgAssistedSettings& settings, const EmgAssistedObserver& observer) {
  mechanics::TrialSettings ts = settings.trial;
  ts.inverseDynamics = ts.musclePaths = true;
  return solveEmgAssisted(model, mechanics::prepareTrial(model, coordinates, loads, &excitations, ts), settings, observer);
}

}  // namespace myoknee::solve
