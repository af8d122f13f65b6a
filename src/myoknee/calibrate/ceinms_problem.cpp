#include "myoknee/calibrate/ceinms_problem.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "myoknee/error.h"

namespace myoknee::calibrate {
namespace {

const io::CeinmsDofSpec& findDof(const io::CeinmsSubject& s, const std::string& name) {
  for (const auto& d : s.dofs)
    if (d.name == name) return d;
  throw InputError(inputMessage("subject", "<dofSet>", "no DoF named '" + name + "' (the calibration step names it)"));
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

muscle::CeinmsCurves ceinmsSubjectCurves(const io::CeinmsSubject& subject) {
  muscle::CeinmsCurves c = muscle::CeinmsCurves::defaults();
  for (const auto& cs : subject.curves) {
    muscle::CeinmsCurve curve(cs.x, cs.y);
    if (cs.name == "activeForceLength") c.activeForceLength = curve;
    else if (cs.name == "passiveForceLength") c.passiveForceLength = curve;
    else if (cs.name == "forceVelocity") c.forceVelocity = curve;
    else if (cs.name == "tendonForceStrain") c.tendonForceStrain = curve;
    else throw InputError(inputMessage("subject", "curve " + cs.name, "unknown curve name"));
  }
  return c;
}

OpenLoopMtuParameters ceinmsMtuParameters(const io::CeinmsSubject& subject, const io::CeinmsMtuSpec& m) {
  OpenLoopMtuParameters p;
  p.mtu.maxIsometricForce = m.maxIsometricForce;
  p.mtu.optimalFibreLength = m.optimalFibreLength;
  p.mtu.tendonSlackLength = m.tendonSlackLength;
  p.mtu.pennationAngleAtOptimal = m.pennationAngle;
  p.mtu.maxContractionVelocity = m.maxContractionVelocity;
  p.mtu.strengthCoefficient = m.strengthCoefficient;
  p.mtu.damping = m.damping >= 0 ? m.damping : subject.damping;
  p.mtu.percentageChange = subject.percentageChange;
  p.c1 = m.c1;
  p.c2 = m.c2;
  p.shapeFactor = m.shapeFactor;
  return p;
}

namespace {

/// Throws InputError naming `file` unless its first time is at or before the first frame, within
/// one of its sample intervals: a file on another time base (EMG 100 s after the lmt) had its first
/// sample paired with every frame, without a word. (Its end is checked frame by frame where the
/// rows are paired; the first EMG value is held over the electromechanical delay, as CEINMS does.)
void requireStartsByFirstFrame(const io::Table& t, const std::vector<double>& frames, const std::string& file, const char* what) {
  if (t.time.empty() || frames.empty()) return;
  const double dt = t.time.size() > 1 ? (t.time.back() - t.time.front()) / static_cast<double>(t.time.size() - 1) : 0.0;
  if (t.time.front() > frames.front() + dt + 1e-4)
    throw InputError(inputMessage(file, "", what + std::string(" covers ") + fmt(t.time.front()) + " … " + fmt(t.time.back()) +
                                                " s and the lmt frames " + fmt(frames.front()) + " … " + fmt(frames.back()) +
                                                " s: it starts after the first frame (are the files' time bases the same?)"));
}

}  // namespace

OpenLoopTrial makeCeinmsOpenLoopTrial(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                      const std::vector<std::string>& muscles, const std::vector<std::string>& dofs,
                                      const std::string& name, const io::CeinmsInputData& input,
                                      std::vector<std::string>& warnings) {
  const io::Table lmt = io::readCeinmsTable(input.lmtFile);
  const io::Table emg = io::readCeinmsTable(input.excitationsFile);
  const io::Table id = io::readCeinmsTable(input.externalTorquesFile);
  const auto nm = static_cast<Eigen::Index>(muscles.size());
  const auto nd = static_cast<Eigen::Index>(dofs.size());
  OpenLoopTrial t;
  t.name = name;
  t.frameTime = lmt.time;
  const Eigen::Index nf = lmt.rows();
  t.lmt.resize(nf, nm);
  for (Eigen::Index j = 0; j < nm; ++j) t.lmt.col(j) = lmt.data.col(lmt.requireColumn(muscles[static_cast<std::size_t>(j)]));
  // Moment arms per DoF, for the MTUs the subject lists on it.
  for (Eigen::Index k = 0; k < nd; ++k) {
    const std::string& dof = dofs[static_cast<std::size_t>(k)];
    std::string file;
    for (const auto& [d, f] : input.momentArmsFiles)
      if (d == dof) file = f;
    if (file.empty()) throw InputError(inputMessage(name, "<momentArmsFiles>", "no moment-arm file for DoF " + dof));
    const io::Table ma = io::readCeinmsTable(file);
    if (ma.rows() != nf) throw InputError(inputMessage(file, "", "has " + std::to_string(ma.rows()) + " rows, the lmt file " + std::to_string(nf)));
    for (Eigen::Index r = 0; r < nf; ++r)
      if (std::abs(ma.time[static_cast<std::size_t>(r)] - lmt.time[static_cast<std::size_t>(r)]) > 1e-6)
        throw InputError(inputMessage(file, "row " + std::to_string(r + 1), "time differs from the lmt file's"));
    Eigen::MatrixXd r = Eigen::MatrixXd::Zero(nf, nm);
    const auto& set = findDof(subject, dof).mtuNames;
    for (Eigen::Index j = 0; j < nm; ++j)
      if (std::find(set.begin(), set.end(), muscles[static_cast<std::size_t>(j)]) != set.end())
        r.col(j) = ma.data.col(ma.requireColumn(muscles[static_cast<std::size_t>(j)]));
    t.momentArm.push_back(std::move(r));
  }
  // External (inverse-dynamics) moments: the first row with time ≥ the frame's.
  requireStartsByFirstFrame(id, t.frameTime, input.externalTorquesFile, "the external torques file");
  t.idMoment.resize(nf, nd);
  for (Eigen::Index k = 0; k < nd; ++k) {
    const std::string& dof = dofs[static_cast<std::size_t>(k)];
    int c = id.column(dof + "_moment");
    if (c < 0) c = id.column(dof);
    if (c < 0) throw InputError(inputMessage(input.externalTorquesFile, "", "no column " + dof + "_moment or " + dof));
    std::size_t row = 0;
    for (Eigen::Index f = 0; f < nf; ++f) {
      const double tf = t.frameTime[static_cast<std::size_t>(f)];
      while (row < id.time.size() && id.time[row] < tf - 1e-4) ++row;
      if (row == id.time.size())
        throw InputError(inputMessage(input.externalTorquesFile, "", "ends before the lmt frame at t = " + fmt(tf)));
      t.idMoment(f, k) = id.data(static_cast<Eigen::Index>(row), c);
    }
  }
  // Excitations: the generator's linear map of the EMG channels (by name), per EMG sample.
  std::vector<int> channel(map.inputs.size());
  for (std::size_t i = 0; i < map.inputs.size(); ++i) {
    channel[i] = emg.requireColumn(map.inputs[i]);
    const auto col = emg.data.col(channel[i]);
    if (emg.rows() > 0 && col.maxCoeff() - col.minCoeff() <= 0) {
      std::string users;
      for (std::size_t o = 0; o < map.outputs.size(); ++o)
        for (const auto& term : map.terms[o])
          if (term.input == static_cast<int>(i)) users += (users.empty() ? "" : " ") + map.outputs[o];
      warnings.push_back(input.excitationsFile + ": EMG channel " + map.inputs[i] + " has no signal (constant " +
                         fmt(col.minCoeff()) + "); the excitation of " + (users.empty() ? "no MTU" : users) +
                         " is constant over the trial");
    }
  }
  t.excitation = Eigen::MatrixXd::Zero(emg.rows(), nm);
  t.hasExcitation.assign(static_cast<std::size_t>(nm), 0);
  for (Eigen::Index j = 0; j < nm; ++j) {
    const std::string& m = muscles[static_cast<std::size_t>(j)];
    const auto it = std::find(map.outputs.begin(), map.outputs.end(), m);
    if (it == map.outputs.end())
      throw InputError(inputMessage("excitation generator", "", "no <excitation> for MTU " + m));
    for (const auto& term : map.terms[static_cast<std::size_t>(it - map.outputs.begin())]) {
      t.excitation.col(j) += term.weight * emg.data.col(channel[static_cast<std::size_t>(term.input)]);
      t.hasExcitation[static_cast<std::size_t>(j)] = 1;
    }
    const double hi = t.excitation.col(j).maxCoeff(), lo = t.excitation.col(j).minCoeff();
    if (hi > 1 || lo < 0)
      warnings.push_back(name + ": the excitation of " + m + " leaves [0, 1] (" + fmt(lo) + " to " + fmt(hi) +
                         "); it is clamped at the activation input, as CEINMS does");
  }
  // Pair each frame with its EMG sample (one global electromechanical delay, as CEINMS).
  const double delay = subject.emDelay;
  requireStartsByFirstFrame(emg, t.frameTime, input.excitationsFile, "the EMG");
  t.frameSample.resize(static_cast<std::size_t>(nf));
  std::size_t s = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const double tf = t.frameTime[static_cast<std::size_t>(f)];
    while (s < emg.time.size() && emg.time[s] + delay < tf - 1e-4) ++s;
    if (s == emg.time.size())
      throw InputError(inputMessage(input.excitationsFile, "", "the EMG ends before the lmt frame at t = " + fmt(tf)));
    t.frameSample[static_cast<std::size_t>(f)] = static_cast<long>(s);
  }
  return t;
}

void addCalibrationParameters(CalibrationProblem& p, const std::vector<std::string>& muscles,
                              const std::vector<io::CeinmsCalibrationParameter>& parameters, std::vector<std::string>& warnings) {
  auto index = [&](const std::string& name, const std::string& where) {
    const auto it = std::find(muscles.begin(), muscles.end(), name);
    if (it == muscles.end())
      throw InputError(inputMessage("calibration", where, "MTU '" + name + "' is not an MTU of the step's DoFs"));
    return static_cast<int>(it - muscles.begin());
  };
  for (const auto& cp : parameters) {
    MtuParameterKind kind = MtuParameterKind::c1;
    for (auto k : {MtuParameterKind::c1, MtuParameterKind::c2, MtuParameterKind::shapeFactor,
                   MtuParameterKind::optimalFibreLength, MtuParameterKind::tendonSlackLength,
                   MtuParameterKind::strengthCoefficient})
      if (cp.name == mtuParameterName(k)) kind = k;
    auto add = [&](std::vector<int> members, const std::string& label) {
      CalibrationParameter q;
      q.kind = kind;
      q.muscles = std::move(members);
      q.relative = cp.relative;
      q.lower = cp.lower;
      q.upper = cp.upper;
      q.label = label;
      p.parameters.push_back(std::move(q));
    };
    using A = io::CeinmsCalibrationParameter::Assignment;
    if (cp.assignment == A::global) {
      std::vector<int> all(muscles.size());
      for (std::size_t j = 0; j < all.size(); ++j) all[j] = static_cast<int>(j);
      add(all, cp.name + " (global)");
    } else if (cp.assignment == A::single) {
      const std::vector<std::string>& list = cp.groups.empty() ? muscles : cp.groups.front();
      for (const auto& m : list) add({index(m, "<parameter> " + cp.name)}, cp.name + " " + m);
    } else {
      for (const auto& g : cp.groups) {
        std::vector<int> members;
        std::string label = cp.name + " (";
        for (const auto& m : g) members.push_back(index(m, "<parameter> " + cp.name + " <muscles>")), label += (members.size() > 1 ? " " : "") + m;
        add(members, label + ")");
      }
    }
  }
  // Starting values outside their ranges: one warning per parameter kind.
  const Eigen::VectorXd x0 = startCoordinates(p);
  for (std::size_t i = 0; i < p.parameters.size();) {
    const auto kind = p.parameters[i].kind;
    std::size_t outside = 0, total = 0, first = 0;
    for (; i < p.parameters.size() && p.parameters[i].kind == kind; ++i, ++total) {
      const auto& q = p.parameters[i];
      const double v = x0[static_cast<Eigen::Index>(i)];
      if (v < q.lower || v > q.upper) first = outside++ ? first : i;
    }
    if (outside > 0) {
      const auto& q = p.parameters[first];
      warnings.push_back(std::string(mtuParameterName(kind)) + ": " + std::to_string(outside) + " of " + std::to_string(total) +
                         " starting values lie outside their range (e.g. " + q.label + " = " +
                         fmt(x0[static_cast<Eigen::Index>(first)]) + ", range [" + fmt(q.lower) + ", " + fmt(q.upper) +
                         "]); the search starts at the nearest bound");
    }
  }
}

CalibrationProblem makeCeinmsCalibrationProblem(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                                const io::CeinmsCalibrationStep& step,
                                                const std::vector<std::string>& trialFiles,
                                                std::vector<std::string>& warnings) {
  CalibrationProblem p;
  p.curves = ceinmsSubjectCurves(subject);
  p.dofs = step.dofs;
  std::vector<std::string> muscles;
  for (const auto& m : subject.mtus) {
    bool used = false;
    for (const auto& d : step.dofs) {
      const auto& set = findDof(subject, d).mtuNames;
      used = used || std::find(set.begin(), set.end(), m.name) != set.end();
    }
    if (!used) continue;
    muscles.push_back(m.name);
    CalibratedMtu c;
    c.name = m.name;
    c.p = ceinmsMtuParameters(subject, m);
    p.start.push_back(c);
  }
  addCalibrationParameters(p, muscles, step.parameters, warnings);
  for (const auto& file : trialFiles) {
    const io::CeinmsInputData in = io::readCeinmsInputData(file);
    p.trials.push_back(makeCeinmsOpenLoopTrial(subject, map, muscles, step.dofs,
                                               std::filesystem::path(file).stem().string(), in, warnings));
  }
  return p;
}

SimulatedAnnealingSettings ceinmsAnnealingSettings(const io::CeinmsCalibrationSettings& s, std::uint64_t seed) {
  SimulatedAnnealingSettings a;
  a.noEpsilon = s.noEpsilon;
  a.rt = s.rt;
  a.T = s.T;
  a.NS = s.NS;
  a.NT = s.NT;
  a.epsilon = s.epsilon;
  a.maxNoEval = s.maxNoEval;
  a.seed = seed;
  return a;
}

}  // namespace myoknee::calibrate
