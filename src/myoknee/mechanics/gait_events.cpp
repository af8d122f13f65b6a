#include "myoknee/mechanics/gait_events.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

namespace myoknee::mechanics {

namespace {

/// A maximal run of samples of one class, in a doubly linked list: samples [first, next run's first).
struct Run {
  Eigen::Index first = 0;
  bool loaded = false;
  std::ptrdiff_t prev = -1, next = -1;
};

/// Merges every run shorter than minDuration into its neighbours, the shortest first (ties: the
/// earliest), O(R log R) for R runs; returns the runs left, in order.
std::vector<Run> mergeShortRuns(std::vector<Run> runs, const std::vector<double>& time, double minDuration) {
  const auto count = static_cast<std::ptrdiff_t>(runs.size());
  auto at = [&](std::ptrdiff_t r) -> Run& { return runs[static_cast<size_t>(r)]; };
  const double afterLast = time.back() + (time.back() - time[time.size() - 2]);
  // A run lasts from its first sample to the next run's first (the last run: one step past the data).
  auto durationOf = [&](std::ptrdiff_t r) {
    const double end = at(r).next >= 0 ? time[static_cast<size_t>(at(at(r).next).first)] : afterLast;
    return end - time[static_cast<size_t>(at(r).first)];
  };
  for (std::ptrdiff_t r = 0; r < count; ++r) at(r).prev = r - 1, at(r).next = r + 1 < count ? r + 1 : -1;
  std::set<std::pair<double, std::ptrdiff_t>> queue;
  std::vector<double> duration(runs.size());
  auto update = [&](std::ptrdiff_t r) {
    queue.erase({duration[static_cast<size_t>(r)], r});
    duration[static_cast<size_t>(r)] = durationOf(r);
    queue.insert({duration[static_cast<size_t>(r)], r});
  };
  for (std::ptrdiff_t r = 0; r < count; ++r) duration[static_cast<size_t>(r)] = durationOf(r), queue.insert({duration[static_cast<size_t>(r)], r});
  std::ptrdiff_t head = 0;
  while (queue.size() > 1 && queue.begin()->first < minDuration) {
    const std::ptrdiff_t r = queue.begin()->second;
    queue.erase(queue.begin());
    const Run run = at(r);
    // Flipping the run joins it with its neighbours (runs alternate).
    if (run.prev < 0) {  // the first run: the next one starts at the data's start
      at(run.next).first = run.first;
      at(run.next).prev = -1;
      head = run.next;
      update(run.next);
    } else if (run.next < 0) {  // the last run: the previous one lasts to the end
      at(run.prev).next = -1;
      update(run.prev);
    } else {  // the previous run absorbs it and the next one
      const Run n = at(run.next);
      queue.erase({duration[static_cast<size_t>(run.next)], run.next});
      at(run.prev).next = n.next;
      if (n.next >= 0) at(n.next).prev = run.prev;
      update(run.prev);
    }
  }
  std::vector<Run> out;
  for (std::ptrdiff_t r = head; r >= 0; r = at(r).next) out.push_back(at(r));
  return out;
}

/// The time the force crosses the threshold between samples k − 1 and k (linear).
double crossing(const std::vector<double>& time, const Eigen::VectorXd& force, Eigen::Index k, double threshold) {
  const double f0 = force[k - 1], f1 = force[k];
  const double w = f1 != f0 ? std::clamp((threshold - f0) / (f1 - f0), 0.0, 1.0) : 0.5;
  const double t0 = time[static_cast<size_t>(k - 1)], t1 = time[static_cast<size_t>(k)];
  return t0 + w * (t1 - t0);
}

std::string timeList(const std::vector<double>& v) {
  std::string s;
  for (double t : v) s += fmt::format("{}{:.4f}", s.empty() ? "" : ", ", t);
  return s.empty() ? "none" : s;
}

}  // namespace

std::vector<double> FootEvents::strikes() const {
  std::vector<double> out;
  for (const auto& c : contacts)
    if (std::isfinite(c.strike)) out.push_back(c.strike);
  return out;
}

std::vector<double> FootEvents::offs() const {
  std::vector<double> out;
  for (const auto& c : contacts)
    if (std::isfinite(c.off)) out.push_back(c.off);
  return out;
}

FootEvents detectFootContacts(const std::vector<double>& time, const Eigen::VectorXd& force, const GaitEventSettings& s) {
  if (static_cast<Eigen::Index>(time.size()) != force.size())
    throw InputError(fmt::format("gait events: {} times and {} force values", time.size(), force.size()));
  if (time.size() < 2) throw InputError("gait events: at least two samples of the vertical force");
  if (!std::isfinite(s.threshold)) throw InputError("gait events: the threshold must be a finite force in N");
  if (!(s.minDuration >= 0) || !std::isfinite(s.minDuration)) throw InputError("gait events: the minimum duration must be ≥ 0 s");
  FootEvents out;
  out.start = time.front();
  out.end = time.back();
  std::vector<Run> runs;
  for (Eigen::Index k = 0; k < force.size(); ++k) {
    if (std::isnan(force[k])) throw InputError(fmt::format("gait events: the vertical force is NaN at {} s", time[static_cast<size_t>(k)]));
    if (k > 0 && !(time[static_cast<size_t>(k)] > time[static_cast<size_t>(k - 1)]))
      throw InputError(fmt::format("gait events: time is not increasing at {} s", time[static_cast<size_t>(k)]));
    out.peak = k == 0 ? force[k] : std::max(out.peak, force[k]);
    const bool loaded = force[k] > s.threshold;
    if (runs.empty() || runs.back().loaded != loaded) runs.push_back({k, loaded, -1, -1});
  }
  runs = mergeShortRuns(std::move(runs), time, s.minDuration);
  for (size_t r = 0; r < runs.size(); ++r) {
    if (!runs[r].loaded) continue;
    FootContact c;
    const Eigen::Index first = runs[r].first, next = r + 1 < runs.size() ? runs[r + 1].first : force.size();
    if (r > 0) c.strike = crossing(time, force, first, s.threshold);
    if (r + 1 < runs.size()) c.off = crossing(time, force, next, s.threshold);
    c.peak = force.segment(first, next - first).maxCoeff();
    out.contacts.push_back(c);
  }
  return out;
}

GaitWindowKind parseGaitWindowKind(const std::string& text, const std::string& what) {
  if (text == "stance") return GaitWindowKind::Stance;
  if (text == "cycle") return GaitWindowKind::Cycle;
  throw InputError(fmt::format("{}=\"{}\": expected stance or cycle", what, text));
}

const char* gaitWindowName(GaitWindowKind kind) { return kind == GaitWindowKind::Stance ? "stance" : "cycle"; }

std::vector<GaitWindow> gaitWindows(const std::vector<double>& strikes, const std::vector<double>& offs, GaitWindowKind kind) {
  std::vector<GaitWindow> out;
  for (size_t i = 0; i < strikes.size(); ++i) {
    const double next = i + 1 < strikes.size() ? strikes[i + 1] : std::numeric_limits<double>::infinity();
    if (kind == GaitWindowKind::Cycle) {
      if (std::isfinite(next)) out.push_back({strikes[i], next});
      continue;
    }
    const auto off = std::upper_bound(offs.begin(), offs.end(), strikes[i]);
    if (off != offs.end() && *off < next) out.push_back({strikes[i], *off});
  }
  return out;
}

GaitWindow chooseGaitWindow(const std::vector<GaitWindow>& windows, GaitWindowKind kind, const GaitWindowChoice& choice, double from,
                            double to, double slack, const std::string& who) {
  std::vector<GaitWindow> within;
  for (const auto& w : windows)
    if (w.start >= from - slack && w.end <= to + slack) within.push_back(w);
  const char* name = gaitWindowName(kind);
  std::string all;
  for (const auto& w : windows) all += fmt::format("{}{:.4f}–{:.4f} s", all.empty() ? "" : ", ", w.start, w.end);
  const std::string range = fmt::format("within the coordinates' {:.4f}–{:.4f} s", from, to);
  const std::string found = windows.empty() ? std::string(kind == GaitWindowKind::Cycle ? "a cycle needs two strikes of the foot, and there are fewer"
                                                                                        : "no strike is followed by an off")
                                            : fmt::format("the {} windows found: {}", name, all);
  const GaitWindow* pick = nullptr;
  if (std::isfinite(choice.at)) {
    for (const auto& w : within)
      if (w.start <= choice.at && choice.at <= w.end) pick = &w;
    if (!pick) throw InputError(fmt::format("{}: no {} window contains {:.4f} s {} ({})", who, name, choice.at, range, found));
  } else {
    if (choice.index < 1) throw InputError(fmt::format("{}: window index {}: expected a whole number ≥ 1", who, choice.index));
    if (static_cast<size_t>(choice.index) > within.size())
      throw InputError(fmt::format("{}: {} {} window{} {} ({}), so there is no window {}", who, within.size(), name, within.size() == 1 ? "" : "s",
                                   range, found, choice.index));
    pick = &within[static_cast<size_t>(choice.index - 1)];
  }
  return {std::max(pick->start, from), std::min(pick->end, to)};
}

FootForce footVerticalForce(const io::ExternalLoads& loads, const std::string& body) {
  FootForce out;
  out.vertical = Eigen::VectorXd::Zero(loads.data.rows());
  std::string others;
  for (const auto& f : loads.forces) {
    if (!f.enabled) continue;
    if (f.appliedToBody != body) {
      if (others.find(f.appliedToBody) == std::string::npos) others += (others.empty() ? "" : ", ") + f.appliedToBody;
      continue;
    }
    if (f.forceExpressedIn != "ground")
      throw InputError(inputMessage(loads.file, "ExternalForce " + f.name,
                                    fmt::format("force_expressed_in_body ground (the vertical force is its y component; got {})", f.forceExpressedIn)));
    out.vertical += loads.data.data.col(f.forceColumns[1]);
    out.forces.push_back(f.name);
  }
  if (out.forces.empty())
    throw InputError(inputMessage(loads.file, "ExternalLoads",
                                  fmt::format("an ExternalForce applied to {} (the foot's body; the forces are applied to: {})", body,
                                              others.empty() ? "none" : others)));
  return out;
}

FootEvents footEventsFromLoads(const io::ExternalLoads& loads, const std::string& body, const GaitEventSettings& settings,
                               const std::string& who) {
  const FootForce f = footVerticalForce(loads, body);
  FootEvents e = detectFootContacts(loads.data.time, f.vertical, settings);
  if (e.contacts.empty()) {
    std::string names;
    for (const auto& n : f.forces) names += (names.empty() ? "" : " + ") + n;
    throw InputError(inputMessage(loads.file, who,
                                  fmt::format("the foot never loads its plates ({}: largest vertical force {:.1f} N against the threshold {:g} N "
                                              "held {:g} s)",
                                              names, e.peak, settings.threshold, settings.minDuration)));
  }
  return e;
}

GaitWindow gaitWindowFromLoads(const io::ExternalLoads& loads, const std::string& body, GaitWindowKind kind, const GaitEventSettings& settings,
                               const GaitWindowChoice& choice, double from, double to, double slack, const std::string& who) {
  const FootEvents e = footEventsFromLoads(loads, body, settings, who);
  try {
    return chooseGaitWindow(gaitWindows(e.strikes(), e.offs(), kind), kind, choice, from, to, slack, who);
  } catch (const InputError& x) {
    throw InputError(fmt::format("{}: {} (strikes {}; offs {}; threshold {:g} N)", loads.file, x.what(), timeList(e.strikes()),
                                 timeList(e.offs()), settings.threshold));
  }
}

}  // namespace myoknee::mechanics
