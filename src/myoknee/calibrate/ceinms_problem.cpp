#include "myoknee/calibrate/ceinms_problem.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "myoknee/error.h"
#include "myoknee/muscle/ceinms_subject.h"
#include "myoknee/muscle/ceinms_trial.h"

namespace myoknee::calibrate {
namespace {

/// A number in a message: 6 significant digits (printf's %g).
std::string number(double v) { return fmt::format("{:.6g}", v); }

}  // namespace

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
                         number(x0[static_cast<Eigen::Index>(first)]) + ", range [" + number(q.lower) + ", " + number(q.upper) +
                         "]); the search starts at the nearest bound");
    }
  }
}

CalibrationProblem makeCeinmsCalibrationProblem(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                                const io::CeinmsCalibrationStep& step,
                                                const std::vector<std::string>& trialFiles,
                                                std::vector<std::string>& warnings) {
  CalibrationProblem p;
  p.curves = muscle::ceinmsSubjectCurves(subject);
  p.dofs = step.dofs;
  std::vector<std::string> muscles;
  for (const auto& m : subject.mtus) {
    bool used = false;
    for (const auto& d : step.dofs) {
      const auto& set = muscle::ceinmsSubjectDof(subject, d).mtuNames;
      used = used || std::find(set.begin(), set.end(), m.name) != set.end();
    }
    if (!used) continue;
    muscles.push_back(m.name);
    CalibratedMtu c;
    c.name = m.name;
    c.p = muscle::ceinmsMtuParameters(subject, m);
    p.start.push_back(c);
  }
  addCalibrationParameters(p, muscles, step.parameters, warnings);
  for (const auto& file : trialFiles) {
    const std::string name = std::filesystem::path(file).stem().string();
    const io::CeinmsTrialTables tables = io::readCeinmsTrialTables(io::readCeinmsInputData(file), step.dofs, name);
    p.trials.push_back(muscle::makeCeinmsOpenLoopTrial(subject, map, muscles, step.dofs, name, tables, warnings));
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
