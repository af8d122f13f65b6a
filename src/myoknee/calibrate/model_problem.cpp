#include "myoknee/calibrate/model_problem.h"

#include "myoknee/calibrate/ceinms_problem.h"
#include "myoknee/error.h"
#include "myoknee/muscle/ceinms_conversion.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace myoknee::calibrate {

std::vector<io::CeinmsCalibrationParameter> defaultModelCalibrationParameters(const std::vector<std::vector<std::string>>& groups) {
  using A = io::CeinmsCalibrationParameter::Assignment;
  std::vector<io::CeinmsCalibrationParameter> p;
  p.push_back({"c1", A::single, {}, false, -0.95, -0.05});
  p.push_back({"c2", A::single, {}, false, -0.95, -0.05});
  p.push_back({"shapeFactor", A::single, {}, false, -2.999, -0.001});
  p.push_back({"optimalFibreLength", A::single, {}, true, 0.85, 1.15});
  p.push_back({"tendonSlackLength", A::single, {}, true, 0.85, 1.15});
  p.push_back({"strengthCoefficient", A::muscleGroups, groups, false, 0.5, 2.5});
  return p;
}

std::vector<std::vector<std::string>> functionalGroups(const std::vector<std::string>& muscles,
                                                       const std::vector<Eigen::VectorXd>& meanMomentArms, double threshold) {
  std::vector<std::vector<int>> patterns;
  std::vector<std::vector<std::string>> groups;
  for (std::size_t j = 0; j < muscles.size(); ++j) {
    std::vector<int> sign;
    for (Eigen::Index k = 0; k < meanMomentArms[j].size(); ++k) {
      const double r = meanMomentArms[j][k];
      sign.push_back(std::abs(r) <= threshold ? 0 : (r > 0 ? 1 : -1));
    }
    std::size_t g = 0;
    while (g < patterns.size() && patterns[g] != sign) ++g;
    if (g == patterns.size()) patterns.push_back(sign), groups.emplace_back();
    groups[g].push_back(muscles[j]);
  }
  return groups;
}

CalibrationProblem makeModelCalibrationProblem(const model::Model& model, const std::vector<ModelCalibrationTrial>& trials,
                                               const ModelCalibrationSettings& settings, std::vector<std::string>& warnings) {
  const std::string& file = model.spec().file;
  if (trials.empty()) throw InputError(inputMessage(file, "calibration", "at least one calibration trial"));
  if (settings.dofs.empty()) throw InputError(inputMessage(file, "calibration", "at least one calibrated degree of freedom"));
  std::vector<model::CoordinateId> dofs;
  for (const auto& d : settings.dofs) {
    const auto c = model.findCoordinate(d);
    if (!c) throw InputError(inputMessage(file, "calibration dofs", "a coordinate of the model (got '" + d + "')"));
    dofs.push_back(*c);
  }
  for (const auto& t : trials) {
    const mechanics::Trial& tr = *t.trial;
    if (tr.freeGeneralizedForce.size() == 0 || tr.paths.length.size() == 0 || tr.emg.size() == 0)
      throw InputError(inputMessage(t.name, "calibration", "a trial with inverse dynamics, muscle paths and EMG"));
    for (std::size_t k = 0; k < dofs.size(); ++k)
      if (tr.freeRow[static_cast<std::size_t>(dofs[k].value)] < 0)
        throw InputError(inputMessage(file, "calibration dofs", "a free coordinate (neither locked nor coupled): " + settings.dofs[k]));
  }

  // Per trial and DoF: the moment arms (frames × model muscles) and ID moments, the secondary
  // coordinates folded onto their driver.
  const Eigen::Index nmAll = static_cast<Eigen::Index>(model.muscles().size());
  std::vector<std::vector<Eigen::MatrixXd>> arms(trials.size());
  std::vector<Eigen::MatrixXd> idMoments(trials.size());
  for (std::size_t t = 0; t < trials.size(); ++t) {
    const mechanics::Trial& tr = *trials[t].trial;
    idMoments[t].resize(tr.frames(), static_cast<Eigen::Index>(dofs.size()));
    std::optional<mechanics::SecondaryFold> fold;
    if (!settings.secondaryCoordinates.empty()) {
      fold = mechanics::fitSecondaryFold(model, tr, settings.secondaryCoordinates, settings.secondaryDriver, "calibration");
      if (std::find(dofs.begin(), dofs.end(), fold->driver) == dofs.end())
        throw InputError(inputMessage(file, "calibration", "the secondary driver " + settings.secondaryDriver + " among the calibrated dofs"));
    }
    for (std::size_t k = 0; k < dofs.size(); ++k) {
      const Eigen::Index kk = static_cast<Eigen::Index>(k);
      if (fold && fold->driver == dofs[k]) {
        arms[t].push_back(mechanics::foldedMomentArm(tr, *fold));
        idMoments[t].col(kk) = mechanics::foldedGeneralizedForce(tr, *fold);
        continue;
      }
      const int col = tr.paths.coordinateColumn[static_cast<std::size_t>(dofs[k].value)];
      arms[t].push_back(col < 0 ? Eigen::MatrixXd::Zero(tr.frames(), nmAll) : tr.paths.momentArm[static_cast<std::size_t>(col)]);
      idMoments[t].col(kk) = tr.freeGeneralizedForce.col(tr.freeRow[static_cast<std::size_t>(dofs[k].value)]);
    }
  }

  // Muscles spanning a calibrated DoF in some trial, and their mean moment arms (for the groups).
  const auto& modelMuscles = model.muscles();
  std::vector<int> used;
  std::vector<Eigen::VectorXd> meanArm;
  for (std::size_t j = 0; j < modelMuscles.size(); ++j) {
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dofs.size()));
    bool spans = false;
    long frames = 0;
    for (std::size_t t = 0; t < trials.size(); ++t)
      for (int f = 0; f < trials[t].trial->frames(); ++f, ++frames)
        for (std::size_t k = 0; k < dofs.size(); ++k) {
          const double r = arms[t][k](f, static_cast<Eigen::Index>(j));
          mean[static_cast<Eigen::Index>(k)] += r;
          spans = spans || std::abs(r) > settings.momentArmThreshold;
        }
    if (!spans) continue;
    used.push_back(static_cast<int>(j));
    meanArm.push_back(mean / static_cast<double>(frames));
  }
  CalibrationProblem p;
  p.curves = muscle::CeinmsCurves::defaults();
  p.dofs = settings.dofs;
  p.form = settings.form;
  p.medialWeight = settings.medialWeight;
  p.lateralWeight = settings.lateralWeight;
  std::vector<std::string> names;
  for (int j : used) {
    CalibratedMtu c;
    c.name = modelMuscles[static_cast<std::size_t>(j)].name;
    c.p.mtu = muscle::ceinmsParametersFromOsim(modelMuscles[static_cast<std::size_t>(j)]);
    c.p.c1 = settings.c1;
    c.p.c2 = settings.c2;
    c.p.shapeFactor = settings.shapeFactor;
    names.push_back(c.name);
    p.start.push_back(c);
  }

  // Trials.
  const Eigen::Index nm = static_cast<Eigen::Index>(used.size()), nd = static_cast<Eigen::Index>(dofs.size());
  std::vector<char> anyExcitation(used.size(), 0);
  for (std::size_t ti = 0; ti < trials.size(); ++ti) {
    const ModelCalibrationTrial& t = trials[ti];
    const mechanics::Trial& tr = *t.trial;
    const Eigen::Index nf = tr.frames();
    muscle::OpenLoopTrial o;
    o.name = t.name;
    o.frameTime = tr.time;
    o.lmt.resize(nf, nm);
    o.momentArm.assign(dofs.size(), Eigen::MatrixXd(nf, nm));
    o.idMoment.resize(nf, nd);
    o.excitation.resize(nf, nm);
    o.frameSample.resize(static_cast<std::size_t>(nf));
    o.hasExcitation.assign(used.size(), 0);
    o.framePacedActivation = true;
    o.steadyStart = true;
    for (Eigen::Index f = 0; f < nf; ++f) o.frameSample[static_cast<std::size_t>(f)] = static_cast<long>(f);
    o.idMoment = idMoments[ti];
    for (Eigen::Index i = 0; i < nm; ++i) {
      const int j = used[static_cast<std::size_t>(i)];
      const bool emg = tr.hasEmg[static_cast<std::size_t>(j)] != 0;
      const bool synth = !emg && t.synthesised.size() > 0 && !std::isnan(t.synthesised(0, j));
      o.hasExcitation[static_cast<std::size_t>(i)] = emg || synth;
      anyExcitation[static_cast<std::size_t>(i)] |= static_cast<char>(emg || synth);
      for (Eigen::Index f = 0; f < nf; ++f) {
        o.lmt(f, i) = tr.paths.length(f, j);
        for (Eigen::Index k = 0; k < nd; ++k)
          o.momentArm[static_cast<std::size_t>(k)](f, i) = arms[ti][static_cast<std::size_t>(k)](f, j);
        o.excitation(f, i) = emg ? tr.emg(f, j) : synth ? t.synthesised(f, j) : 0.0;
      }
    }
    if (t.contact) {
      ContactForceMap c;
      c.medialOffset = t.contact->medialOffset;
      c.lateralOffset = t.contact->lateralOffset;
      c.medialGain.resize(nf, nm);
      c.lateralGain.resize(nf, nm);
      for (Eigen::Index i = 0; i < nm; ++i) {
        c.medialGain.col(i) = t.contact->medialGain.col(used[static_cast<std::size_t>(i)]);
        c.lateralGain.col(i) = t.contact->lateralGain.col(used[static_cast<std::size_t>(i)]);
      }
      p.contact.push_back(std::move(c));
    }
    p.trials.push_back(std::move(o));
  }
  if (!p.contact.empty() && p.contact.size() != p.trials.size())
    throw InputError(inputMessage(file, "calibration", "a knee contact map for every trial or for none"));
  std::string none;
  for (std::size_t i = 0; i < used.size(); ++i)
    if (!anyExcitation[i]) none += (none.empty() ? "" : ", ") + names[i];
  if (!none.empty())
    warnings.push_back("calibration: muscles without EMG or a synthesised excitation carry no force: " + none);

  const std::vector<io::CeinmsCalibrationParameter> parameters =
      settings.parameters.empty() ? defaultModelCalibrationParameters(functionalGroups(names, meanArm, settings.momentArmThreshold))
                                  : settings.parameters;
  addCalibrationParameters(p, names, parameters, warnings);
  return p;
}

}  // namespace myoknee::calibrate
