#include "myoknee/study/trial_inputs.h"

#include "myoknee/error.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/c3d_force_plates.h"
#include "myoknee/mechanics/gait_events.h"
#include "myoknee/mechanics/inverse_kinematics.h"
#include "myoknee/signal/emg.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

namespace myoknee::study {

namespace fs = std::filesystem;

namespace {

bool emgIsC3d(const TrialSpec& trial) { return fs::path(trial.emg).extension() == ".c3d"; }

/// The c3d frame at t = 0 of the coordinates: c3d_frame_at_zero for a .c3d EMG file, the first
/// frame of the trial's own .c3d.
int frameAtZero(const TrialSpec& trial, const io::C3dFile& c3d) {
  return emgIsC3d(trial) && trial.c3dFrameAtZero >= 0 ? trial.c3dFrameAtZero : c3d.firstFrame;
}

std::string eventsFile(const TrialSpec& trial) { return emgIsC3d(trial) ? trial.emg : trial.c3d; }

}  // namespace

const io::C3dFile* TrialFiles::eventsC3d() const {
  if (emgC3d) return &*emgC3d;
  return c3d ? &*c3d : nullptr;
}

bool trialHasEmg(const SubjectSpec& subject, const TrialSpec& trial) {
  return !trial.emg.empty() || (!trial.c3d.empty() && !subject.emgMap.empty());
}

TrialFiles readTrialFiles(const SubjectSpec& subject, const TrialSpec& trial, bool emg) {
  TrialFiles f;
  if (!trial.coordinates.empty()) f.coordinates = io::readSto(trial.coordinates);
  if (!trial.c3d.empty()) f.c3d = io::readC3d(trial.c3d);
  if (!trial.ikTasks.empty()) f.ikTasks = io::readIKTaskSet(trial.ikTasks);
  if (!trial.externalLoads.empty()) {
    f.externalLoads = io::readExternalLoads(trial.externalLoads, trial.grf.empty() ? std::nullopt : std::optional<std::string>(trial.grf));
    f.warnings.insert(f.warnings.end(), f.externalLoads->warnings.begin(), f.externalLoads->warnings.end());
  }
  // A .c3d EMG file holds the EMG and the gait events a window takes.
  if (emgIsC3d(trial) && (emg || !trial.window.empty())) f.emgC3d = io::readC3d(trial.emg);
  if (emg) {
    if (!trialHasEmg(subject, trial)) throw InputError("trial " + trial.name + ": the variant uses EMG and the trial has none (emg)");
    if (!subject.emgMap.empty()) f.emgMap = io::readEmgMap(subject.emgMap);
    const bool fromC3d = emgIsC3d(trial) || (trial.emg.empty() && !trial.c3d.empty());
    if (fromC3d && !f.emgMap)
      throw InputError("subject " + subject.name + ": EMG from the analog channels of a .c3d needs emg_map (channel → muscle)");
    if (!trial.emg.empty() && !emgIsC3d(trial)) f.emgEnvelopes = io::readSto(trial.emg, true);
  }
  if (trial.hasContactReference) f.contactReference = io::readSto(trial.contactReference.file);
  return f;
}

io::Table trialCoordinates(const TrialSpec& trial, const TrialFiles& files, const model::Model& model,
                           std::vector<std::string>& warnings) {
  if (files.coordinates) return *files.coordinates;
  if (!files.c3d) throw InputError("trial " + trial.name + ": no coordinates (a coordinates file or a .c3d of its markers)");
  const io::MarkerTable markers = io::c3dMarkerTable(*files.c3d, io::parseAxisRotation(trial.c3dRotation));
  const io::IKTaskSet* tasks = files.ikTasks ? &*files.ikTasks : nullptr;
  const mechanics::IKProblem problem = mechanics::makeIKProblem(model, markers, tasks);
  mechanics::IKResult ik = mechanics::runInverseKinematics(model, markers, problem, markers.time.front(), markers.time.back());
  int bad = 0;
  for (const auto& st : ik.status) bad += st.converged ? 0 : 1;
  warnings.push_back(fmt::format("{}: inverse kinematics of {} frames ({} markers tracked{}), {} not converged, marker RMS error mean {:.1f} mm",
                                 trial.c3d, ik.status.size(), problem.markers.size(), tasks ? ", tasks " + trial.ikTasks : ", weight 1",
                                 bad, 1000 * mechanics::meanMarkerRms(ik.markerErrors)));
  ik.coordinates.comments.push_back("inverse kinematics by myoknee of the markers of " + trial.c3d);
  return ik.coordinates;
}

std::unique_ptr<mechanics::ExternalLoadSet> trialLoads(const TrialSpec& trial, const TrialFiles& files, const model::Model& model,
                                                       std::vector<std::string>& warnings) {
  if (files.externalLoads) return std::make_unique<mechanics::ExternalLoadSet>(model, *files.externalLoads);
  if (!files.c3d) return nullptr;
  const io::C3dFile& c3d = *files.c3d;
  io::ForcePlateOptions opt;
  opt.unloaded = io::CopWhenUnloaded::Zero;
  const auto plates = io::calcForcePlateLoads(c3d, opt);
  if (plates.empty()) return nullptr;
  std::vector<io::PlateFootAssignment> feet = io::assignPlatesToFeet(c3d, plates, opt.fzThreshold);
  for (const auto& [plate, side] : trial.plateFeet) {
    if (plate < 1 || plate > static_cast<int>(feet.size()))
      throw InputError(inputMessage(trial.c3d, "plate_feet", fmt::format("a plate from 1 to {} (got {})", feet.size(), plate)));
    auto& p = feet[static_cast<size_t>(plate - 1)];
    p.side = side == "none" ? "" : side;
    p.note = "as given";
  }
  io::ExternalLoads ext = io::externalLoadsForPlates(feet, trial.leftFootBody, trial.rightFootBody);
  ext.file = trial.c3d;
  ext.data = io::c3dGrfTable(c3d, plates, io::parseAxisRotation(trial.c3dRotation));
  io::resolveExternalForceColumns(ext);
  for (const auto& p : feet)
    warnings.push_back(fmt::format("{}: force plate {} {}{}", trial.c3d, p.plate,
                                   p.side.empty() ? std::string("not applied") : "applied to the " + p.side + " foot (" +
                                                                                    (p.side == "left" ? trial.leftFootBody : trial.rightFootBody) + ")",
                                   p.note.empty() ? fmt::format(", COP {:.3f} m from its markers (median)", p.medianDistance) : " — " + p.note));
  return std::make_unique<mechanics::ExternalLoadSet>(model, ext);
}

io::Table trialExcitations(const TrialSpec& trial, const TrialFiles& files, const model::Model& model,
                           std::vector<std::string>& warnings) {
  std::vector<std::string> muscles;
  for (const auto& m : model.muscles()) muscles.push_back(m.name);
  if (files.emgEnvelopes) return io::muscleExcitations(*files.emgEnvelopes, files.emgMap ? &*files.emgMap : nullptr, muscles, warnings);
  const io::C3dFile* c3d = files.eventsC3d();
  if (!c3d || !files.emgMap) throw InputError("trial " + trial.name + ": no EMG was read (an emg file, or a .c3d with the subject's emg_map)");
  io::Table raw = io::c3dAnalogTable(*c3d, files.emgMap->channels());
  const double shift = -(frameAtZero(trial, *c3d) - c3d->firstFrame) / c3d->frameRate;
  for (double& t : raw.time) t += shift;
  return signal::calcExcitations(raw, {}, *files.emgMap, muscles, nullptr, signal::EmgSettings{}).excitations;
}

std::pair<double, double> trialWindow(const SubjectSpec& subject, const TrialSpec& trial, const TrialFiles& files, const io::Table& q) {
  if (trial.window.empty())
    return {std::isfinite(trial.start) ? trial.start : q.time.front(), std::isfinite(trial.end) ? trial.end : q.time.back()};
  const bool left = subject.kneeJoint.size() > 2 && subject.kneeJoint.compare(subject.kneeJoint.size() - 2, 2, "_l") == 0;
  const std::string side = left ? "Left" : "Right";
  const mechanics::GaitWindowKind kind = mechanics::parseGaitWindowKind(trial.window, "window");
  const mechanics::GaitWindowChoice choice{trial.windowIndex, trial.windowAt};
  const io::C3dFile* c3d = files.eventsC3d();
  if (!c3d) {  // the force plates of the trial's ExternalLoads (mechanics/gait_events.h)
    if (!files.externalLoads)
      throw InputError("trial " + trial.name + ": window " + trial.window + " takes the gait events of a .c3d or the plates of external_loads");
    const std::string body = left ? trial.leftFootBody : trial.rightFootBody;
    const double step = (q.time.back() - q.time.front()) / std::max<double>(1, static_cast<double>(q.time.size()) - 1);
    const auto w = mechanics::gaitWindowFromLoads(*files.externalLoads, body, kind, {trial.windowThreshold, trial.windowMinDuration}, choice,
                                                  q.time.front(), q.time.back(), 1.5 * step,
                                                  fmt::format("trial {}, {} foot ({})", trial.name, left ? "left" : "right", body));
    return {w.start, w.end};
  }
  const std::string file = eventsFile(trial);
  const double shift = (frameAtZero(trial, *c3d) - 1) / c3d->pointRate;  // c3d event time: frame 1 at 0 s
  const double slack = 1.5 / c3d->pointRate;
  std::vector<double> strikes, offs;
  for (const auto& e : c3d->events) {
    if (e.context != side) continue;
    const double t = e.time - shift;
    if (e.label == "Foot Strike") strikes.push_back(t);
    else if (e.label == "Foot Off") offs.push_back(t);
  }
  std::sort(strikes.begin(), strikes.end());
  std::sort(offs.begin(), offs.end());
  const auto w = mechanics::chooseGaitWindow(mechanics::gaitWindows(strikes, offs, kind), kind, choice, q.time.front(), q.time.back(), slack,
                                             fmt::format("{}: EVENT: {} Foot Strike/{}", file, side,
                                                         kind == mechanics::GaitWindowKind::Stance ? "Foot Off" : "Foot Strike"));
  return {w.start, w.end};
}

std::pair<double, double> emgCoveredWindow(const TrialSpec& trial, std::pair<double, double> window, const io::Table& excitations,
                                           double delay, double step, std::vector<std::string>& warnings) {
  if (trial.window.empty() || excitations.time.empty()) return window;
  const double first = excitations.time.front() + step, last = excitations.time.back() + delay;
  const std::pair<double, double> cut{std::max(window.first, first), std::min(window.second, last)};
  if (cut != window)
    warnings.push_back(fmt::format("trial {}: the {} window {:.4f}–{:.4f} s cut to {:.4f}–{:.4f} s, the frames the EMG covers ({:.4f}–{:.4f} s; "
                                   "electromechanical delay {:.3f} s)",
                                   trial.name, trial.window, window.first, window.second, cut.first, cut.second, first,
                                   excitations.time.back(), delay));
  return cut;
}

double frameStep(const io::Table& coordinates) {
  const size_t n = coordinates.time.size();
  return n < 2 ? 0.0 : (coordinates.time.back() - coordinates.time.front()) / static_cast<double>(n - 1);
}

}  // namespace myoknee::study
