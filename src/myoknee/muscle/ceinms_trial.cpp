#include "myoknee/muscle/ceinms_trial.h"

#include "myoknee/error.h"
#include "myoknee/muscle/ceinms_subject.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace myoknee::muscle {
namespace {

/// A number in a message: 6 significant digits (printf's %g).
std::string number(double v) { return fmt::format("{:.6g}", v); }

/// Throws InputError naming `file` unless its first time is at or before the first frame, within
/// one of its sample intervals: a file on another time base (EMG 100 s after the lmt) had its first
/// sample paired with every frame, without a word. (Its end is checked frame by frame where the
/// rows are paired; the first EMG value is held over the electromechanical delay, as CEINMS does.)
void requireStartsByFirstFrame(const Table& t, const std::vector<double>& frames, const std::string& file, const char* what) {
  if (t.time.empty() || frames.empty()) return;
  const double dt = t.time.size() > 1 ? (t.time.back() - t.time.front()) / static_cast<double>(t.time.size() - 1) : 0.0;
  if (t.time.front() > frames.front() + dt + 1e-4)
    throw InputError(inputMessage(file, "", what + std::string(" covers ") + number(t.time.front()) + " … " + number(t.time.back()) +
                                                " s and the lmt frames " + number(frames.front()) + " … " + number(frames.back()) +
                                                " s: it starts after the first frame (are the files' time bases the same?)"));
}

/// Per DoF, frames × muscles: the moment arms of the MTUs the subject lists on the DoF (0 elsewhere).
void momentArms(const io::CeinmsSubject& subject, const std::vector<std::string>& muscles, const std::vector<std::string>& dofs,
                const io::CeinmsTrialTables& in, OpenLoopTrial& t) {
  const Table& lmt = in.lmt;
  const Eigen::Index nf = lmt.rows(), nm = static_cast<Eigen::Index>(muscles.size());
  for (std::size_t k = 0; k < dofs.size(); ++k) {
    const std::string& file = in.momentArmFiles[k];
    const Table& ma = in.momentArms[k];
    if (ma.rows() != nf) throw InputError(inputMessage(file, "", "has " + std::to_string(ma.rows()) + " rows, the lmt file " + std::to_string(nf)));
    for (Eigen::Index r = 0; r < nf; ++r)
      if (std::abs(ma.time[static_cast<std::size_t>(r)] - lmt.time[static_cast<std::size_t>(r)]) > 1e-6)
        throw InputError(inputMessage(file, "row " + std::to_string(r + 1), "time differs from the lmt file's"));
    Eigen::MatrixXd r = Eigen::MatrixXd::Zero(nf, nm);
    const auto& set = ceinmsSubjectDof(subject, dofs[k]).mtuNames;
    for (Eigen::Index j = 0; j < nm; ++j)
      if (std::find(set.begin(), set.end(), muscles[static_cast<std::size_t>(j)]) != set.end())
        r.col(j) = ma.data.col(ma.requireColumn(muscles[static_cast<std::size_t>(j)]));
    t.momentArm.push_back(std::move(r));
  }
}

/// External (inverse-dynamics) moments at the frames: the first row with time ≥ the frame's.
void externalMoments(const std::vector<std::string>& dofs, const io::CeinmsTrialTables& in, OpenLoopTrial& t) {
  const Table& id = in.externalTorques;
  const std::string& file = in.files.externalTorquesFile;
  requireStartsByFirstFrame(id, t.frameTime, file, "the external torques file");
  const Eigen::Index nf = static_cast<Eigen::Index>(t.frameTime.size());
  t.idMoment.resize(nf, static_cast<Eigen::Index>(dofs.size()));
  for (std::size_t k = 0; k < dofs.size(); ++k) {
    int c = id.column(dofs[k] + "_moment");
    if (c < 0) c = id.column(dofs[k]);
    if (c < 0) throw InputError(inputMessage(file, "", "no column " + dofs[k] + "_moment or " + dofs[k]));
    std::size_t row = 0;
    for (Eigen::Index f = 0; f < nf; ++f) {
      const double tf = t.frameTime[static_cast<std::size_t>(f)];
      while (row < id.time.size() && id.time[row] < tf - 1e-4) ++row;
      if (row == id.time.size()) throw InputError(inputMessage(file, "", "ends before the lmt frame at t = " + number(tf)));
      t.idMoment(f, static_cast<Eigen::Index>(k)) = id.data(static_cast<Eigen::Index>(row), c);
    }
  }
}

/// Excitations: the generator's linear map of the EMG channels (by name), per EMG sample.
void excitations(const io::CeinmsExcitationMap& map, const std::vector<std::string>& muscles, const std::string& name,
                 const io::CeinmsTrialTables& in, OpenLoopTrial& t, std::vector<std::string>& warnings) {
  const Table& emg = in.excitations;
  std::vector<int> channel(map.inputs.size());
  for (std::size_t i = 0; i < map.inputs.size(); ++i) {
    channel[i] = emg.requireColumn(map.inputs[i]);
    const auto col = emg.data.col(channel[i]);
    if (emg.rows() > 0 && col.maxCoeff() - col.minCoeff() <= 0) {
      std::string users;
      for (std::size_t o = 0; o < map.outputs.size(); ++o)
        for (const auto& term : map.terms[o])
          if (term.input == static_cast<int>(i)) users += (users.empty() ? "" : " ") + map.outputs[o];
      warnings.push_back(in.files.excitationsFile + ": EMG channel " + map.inputs[i] + " has no signal (constant " +
                         number(col.minCoeff()) + "); the excitation of " + (users.empty() ? "no MTU" : users) +
                         " is constant over the trial");
    }
  }
  const auto nm = static_cast<Eigen::Index>(muscles.size());
  t.excitation = Eigen::MatrixXd::Zero(emg.rows(), nm);
  t.hasExcitation.assign(static_cast<std::size_t>(nm), 0);
  for (Eigen::Index j = 0; j < nm; ++j) {
    const std::string& m = muscles[static_cast<std::size_t>(j)];
    const auto it = std::find(map.outputs.begin(), map.outputs.end(), m);
    if (it == map.outputs.end()) throw InputError(inputMessage("excitation generator", "", "no <excitation> for MTU " + m));
    for (const auto& term : map.terms[static_cast<std::size_t>(it - map.outputs.begin())]) {
      t.excitation.col(j) += term.weight * emg.data.col(channel[static_cast<std::size_t>(term.input)]);
      t.hasExcitation[static_cast<std::size_t>(j)] = 1;
    }
    const double hi = t.excitation.col(j).maxCoeff(), lo = t.excitation.col(j).minCoeff();
    if (hi > 1 || lo < 0)
      warnings.push_back(name + ": the excitation of " + m + " leaves [0, 1] (" + number(lo) + " to " + number(hi) +
                         "); it is clamped at the activation input, as CEINMS does");
  }
}

/// Pairs each frame with its EMG sample (one global electromechanical delay, as CEINMS).
void frameSamples(double delay, const io::CeinmsTrialTables& in, OpenLoopTrial& t) {
  const Table& emg = in.excitations;
  requireStartsByFirstFrame(emg, t.frameTime, in.files.excitationsFile, "the EMG");
  const std::size_t nf = t.frameTime.size();
  t.frameSample.resize(nf);
  std::size_t s = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const double tf = t.frameTime[f];
    while (s < emg.time.size() && emg.time[s] + delay < tf - 1e-4) ++s;
    if (s == emg.time.size())
      throw InputError(inputMessage(in.files.excitationsFile, "", "the EMG ends before the lmt frame at t = " + number(tf)));
    t.frameSample[f] = static_cast<long>(s);
  }
}

}  // namespace

OpenLoopTrial makeCeinmsOpenLoopTrial(const io::CeinmsSubject& subject, const io::CeinmsExcitationMap& map,
                                      const std::vector<std::string>& muscles, const std::vector<std::string>& dofs,
                                      const std::string& name, const io::CeinmsTrialTables& tables,
                                      std::vector<std::string>& warnings) {
  if (tables.momentArms.size() != dofs.size() || tables.momentArmFiles.size() != dofs.size())
    throw std::logic_error("makeCeinmsOpenLoopTrial: the tables were read for other DoFs");
  const Table& lmt = tables.lmt;
  OpenLoopTrial t;
  t.name = name;
  t.frameTime = lmt.time;
  t.lmt.resize(lmt.rows(), static_cast<Eigen::Index>(muscles.size()));
  for (std::size_t j = 0; j < muscles.size(); ++j) t.lmt.col(static_cast<Eigen::Index>(j)) = lmt.data.col(lmt.requireColumn(muscles[j]));
  momentArms(subject, muscles, dofs, tables, t);
  externalMoments(dofs, tables, t);
  excitations(map, muscles, name, tables, t, warnings);
  frameSamples(subject.emDelay, tables, t);
  return t;
}

}  // namespace myoknee::muscle
