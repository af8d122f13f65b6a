#include "myoknee/solve/ceinms_execution.h"

#include "myoknee/error.h"
#include "myoknee/muscle/activation.h"
#include "myoknee/muscle/ceinms_subject.h"
#include "myoknee/muscle/ceinms_trial.h"
#include "myoknee/muscle/open_loop.h"

#include <algorithm>
#include <cmath>

namespace myoknee::solve {
namespace {


int indexOf(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

/// The tables of the result over the trial's frames (muscle and DoF columns).
void makeTables(const muscle::OpenLoopTrial& t, CeinmsExecutionResult& r) {
  EmgAssistedResult& o = r.run;
  const char* mode = r.hybrid ? "CEINMS hybrid" : "CEINMS open-loop";
  o.excitation = makeTable(std::string(mode) + " excitations", o.muscles, t.frameTime);
  o.activation = makeTable(std::string(mode) + " activations", o.muscles, t.frameTime);
  o.force = makeTable(std::string(mode) + " muscle forces", o.muscles, t.frameTime);
  o.fibreLength = makeTable(std::string(mode) + " fibre lengths", o.muscles, t.frameTime);
  o.fibreVelocity = makeTable(std::string(mode) + " fibre velocities", o.muscles, t.frameTime);
  r.normFibreLength = makeTable(std::string(mode) + " normalised fibre lengths", o.muscles, t.frameTime);
  r.normFibreVelocity = makeTable(std::string(mode) + " normalised fibre velocities", o.muscles, t.frameTime);
  r.pennation = makeTable(std::string(mode) + " pennation angles", o.muscles, t.frameTime);
  o.torque = makeTable(std::string(mode) + " joint torques", o.coordinates, t.frameTime);
  o.inverseDynamics = makeTable("external torques", o.coordinates, t.frameTime);
  o.inverseDynamics.data = t.idMoment;
  std::vector<std::string> withEmg;
  for (std::size_t j = 0; j < o.muscles.size(); ++j)
    if (o.hasEmg[j]) withEmg.push_back(o.muscles[j]);
  o.emgTarget = makeTable("EMG excitations at the frames (after the electromechanical delay, clamped to [0, 1])", withEmg, t.frameTime);
  for (long f = 0; f < t.frames(); ++f)
    for (std::size_t j = 0, c = 0; j < o.muscles.size(); ++j)
      if (o.hasEmg[j])
        o.emgTarget.data(f, static_cast<Eigen::Index>(c++)) =
            std::clamp(t.excitation(t.frameSample[static_cast<std::size_t>(f)], static_cast<Eigen::Index>(j)), 0.0, 1.0);
}

void runOpenLoop(const muscle::CeinmsCurves& curves, const std::vector<muscle::OpenLoopMtuParameters>& p,
                 const muscle::OpenLoopTrial& t, CeinmsExecutionResult& r) {
  EmgAssistedResult& o = r.run;
  muscle::OpenLoopWorkspace ws;
  ws.reserve(t.frames());
  std::vector<double> a(static_cast<std::size_t>(t.frames())), lm(a.size()), v(a.size()), unit(a.size());
  for (std::size_t j = 0; j < p.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    muscle::simulateOpenLoopMtu(curves, p[j], t, static_cast<long>(j), ws, {a.data(), lm.data(), v.data(), unit.data()});
    for (long f = 0; f < t.frames(); ++f) {
      const auto k = static_cast<std::size_t>(f);
      o.excitation.data(f, jj) = std::clamp(t.excitation(t.frameSample[k], jj), 0.0, 1.0);
      o.activation.data(f, jj) = a[k];
      o.fibreLength.data(f, jj) = lm[k];
      o.fibreVelocity.data(f, jj) = v[k];
      o.force.data(f, jj) = p[j].mtu.strengthCoefficient * unit[k];
    }
  }
  for (std::size_t k = 0; k < t.momentArm.size(); ++k)
    o.torque.data.col(static_cast<Eigen::Index>(k)) = t.momentArm[k].cwiseProduct(o.force.data).rowwise().sum();
}

}  // namespace

CeinmsExecutionResult runCeinmsExecution(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                         const io::CeinmsExecution& execution, const io::CeinmsInputData& input,
                                         const std::string& trialName, const EmgAssistedSolverSettings& solverSettings,
                                         const EmgAssistedObserver& observer) {
  CeinmsExecutionResult r;
  r.hybrid = execution.type == io::CeinmsExecution::Type::hybrid;
  EmgAssistedResult& o = r.run;
  for (const auto& m : subject.mtus) o.muscles.push_back(m.name);
  for (const auto& d : subject.dofs) o.coordinates.push_back(d.name);
  for (const auto* list : {&execution.synthMtus, &execution.adjustMtus})
    for (const auto& name : *list)
      if (indexOf(o.muscles, name) < 0)
        throw InputError(inputMessage("execution", list == &execution.synthMtus ? "<synthMTUs>" : "<adjustMTUs>",
                                      "MTU '" + name + "' is not in the subject's <mtuSet>"));
  muscle::OpenLoopTrial t = muscle::makeCeinmsOpenLoopTrial(subject, map, o.muscles, o.coordinates, trialName,
                                                            io::readCeinmsTrialTables(input, o.coordinates, trialName), o.warnings);
  t.onlineVelocity = execution.online;
  o.hasEmg = t.hasExcitation;
  for (const auto& name : execution.adjustMtus)
    if (!o.hasEmg[static_cast<std::size_t>(indexOf(o.muscles, name))])
      throw InputError(inputMessage("execution", "<adjustMTUs>",
                                    "MTU '" + name + "' has no EMG in the excitation generator: it cannot be tracked (list it in <synthMTUs>)"));
  makeTables(t, r);

  const muscle::CeinmsCurves curves = muscle::ceinmsSubjectCurves(subject);
  std::vector<muscle::OpenLoopMtuParameters> p;
  for (const auto& m : subject.mtus) p.push_back(muscle::ceinmsMtuParameters(subject, m));
  const bool stiff = execution.tendon == io::CeinmsExecution::Tendon::stiff;

  if (!r.hybrid) {
    if (!stiff)
      throw InputError(inputMessage("execution", "<tendon>", "open-loop runs the <stiff/> tendon only yet (CEINMS's calibration tendon)"));
    runOpenLoop(curves, p, t, r);
  } else {
    const int nm = static_cast<int>(o.muscles.size()), nd = static_cast<int>(o.coordinates.size());
    std::vector<EmgAssistedMuscle> muscles;
    for (int j = 0; j < nm; ++j) {
      EmgAssistedMuscle m;
      m.name = o.muscles[static_cast<std::size_t>(j)];
      m.mtu = p[static_cast<std::size_t>(j)].mtu;
      m.filter = muscle::makeActivationFilter(p[static_cast<std::size_t>(j)].c1, p[static_cast<std::size_t>(j)].c2,
                                              ("subject MTU " + m.name).c_str());
      m.shapeFactor = p[static_cast<std::size_t>(j)].shapeFactor;
      muscles.push_back(m);
    }
    EmgAssistedFrameInput in(nm, nd);
    for (int j = 0; j < nm; ++j) {
      const std::string& name = o.muscles[static_cast<std::size_t>(j)];
      const bool adjust = indexOf(execution.adjustMtus, name) >= 0, synth = indexOf(execution.synthMtus, name) >= 0;
      in.free[static_cast<std::size_t>(j)] = adjust || synth ? 1 : 0;
      in.tracked[static_cast<std::size_t>(j)] = adjust ? 1 : 0;
    }
    // Muscles in neither list keep their EMG; a synthesised muscle's EMG is not used.
    std::vector<char> emgUsed(static_cast<std::size_t>(nm));
    for (int j = 0; j < nm; ++j)
      emgUsed[static_cast<std::size_t>(j)] = o.hasEmg[static_cast<std::size_t>(j)] && indexOf(execution.synthMtus, o.muscles[static_cast<std::size_t>(j)]) < 0;
    // The EMG at each frame and, before the first frame, the filter run over the EMG samples.
    Eigen::MatrixXd emg(t.frames(), nm);
    for (long f = 0; f < t.frames(); ++f)
      for (int j = 0; j < nm; ++j) emg(f, j) = std::clamp(t.excitation(t.frameSample[static_cast<std::size_t>(f)], j), 0.0, 1.0);
    EmgAssistedFrames frames;
    frames.time = &t.frameTime;
    frames.tauId = &t.idMoment;
    frames.momentArm = &t.momentArm;
    frames.lmt = &t.lmt;
    frames.emg = &emg;
    for (int j = 0; j < nm; ++j) frames.column.push_back(j);
    frames.startNeural.resize(static_cast<std::size_t>(nm));
    const long first = t.frames() > 0 ? t.frameSample[0] : 0;
    for (int j = 0; j < nm; ++j)
      for (long s = 0; s < first; ++s)
        muscle::stepNeural(muscles[static_cast<std::size_t>(j)].filter, frames.startNeural[static_cast<std::size_t>(j)],
                           emgUsed[static_cast<std::size_t>(j)] ? t.excitation(s, j) : 0.0);
    Eigen::MatrixXd velocity;
    if (stiff) {
      velocity.resize(t.frames(), nm);
      muscle::OpenLoopWorkspace ws;
      ws.reserve(t.frames());
      std::vector<double> lm(static_cast<std::size_t>(t.frames())), v(lm.size());
      for (int j = 0; j < nm; ++j) {
        for (long f = 0; f < t.frames(); ++f) lm[static_cast<std::size_t>(f)] = muscle::ceinmsStiffFibreLength(muscles[static_cast<std::size_t>(j)].mtu, t.lmt(f, j));
        muscle::ceinmsFibreVelocities(t.frameTime.data(), lm.data(), t.frames(), true, ws, v.data());
        for (long f = 0; f < t.frames(); ++f) velocity(f, j) = v[static_cast<std::size_t>(f)];
      }
      frames.stiffFibreVelocity = &velocity;
    }
    // The solver reads ẽ only where the muscle has EMG it uses.
    const std::vector<char> hasEmg = o.hasEmg;
    o.hasEmg = emgUsed;
    o.frames.resize(static_cast<std::size_t>(t.frames()));
    solveEmgAssistedFrames(curves, muscles, frames, {execution.alpha, execution.beta, execution.gamma}, solverSettings, in, o, observer);
    o.hasEmg = hasEmg;
  }
  // What CEINMS also writes: l̃, ṽ and φ at each frame's state.
  for (std::size_t j = 0; j < o.muscles.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    for (long f = 0; f < t.frames(); ++f) {
      const muscle::CeinmsFibreForce ff = muscle::ceinmsFibreForce(curves, p[j].mtu, o.activation.data(f, jj), o.fibreLength.data(f, jj),
                                                                   o.fibreVelocity.data(f, jj));
      r.normFibreLength.data(f, jj) = ff.normFibreLength;
      r.normFibreVelocity.data(f, jj) = ff.normFibreVelocity;
      r.pennation.data(f, jj) = ff.pennation;
    }
  }
  return r;
}

}  // namespace myoknee::solve
