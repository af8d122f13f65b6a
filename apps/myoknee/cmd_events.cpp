// myoknee events: the gait events of a trial from the vertical force of its plates (ExternalLoads
// + GRF; mechanics/gait_events.h): per foot its contacts (strike, off), stance and cycle windows,
// as CSV on stdout and in --out; a summary per foot on stderr.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/mechanics/gait_events.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <filesystem>
#include <sstream>

namespace myoknee::cli {

namespace {

struct EventsArgs {
  std::string externalLoads, grf, out, foot = "both", leftBody = "calcn_l", rightBody = "calcn_r";
  double threshold = 15, minDuration = 0.02;
  double start = -std::numeric_limits<double>::infinity(), end = std::numeric_limits<double>::infinity();
  bool overwrite = false;
};

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string(); }

/// The CSV rows of one foot: contacts (overlapping [start, end]), stances and cycles (within it, numbered from 1).
void footRows(const std::string& foot, const std::string& body, const mechanics::FootEvents& e, const EventsArgs& a, std::ostream& csv) {
  int stances = 0, cycles = 0, n = 0;
  for (const auto& c : e.contacts) {
    const double s = std::isfinite(c.strike) ? c.strike : e.start, o = std::isfinite(c.off) ? c.off : e.end;
    if (o < a.start || s > a.end) continue;
    csv << fmt::format("{},{},contact,{},{},{},{},{:.1f}\n", foot, body, ++n, num(c.strike), num(c.off), num(c.off - c.strike), c.peak);
  }
  const std::vector<double> strikes = e.strikes(), offs = e.offs();
  for (const auto kind : {mechanics::GaitWindowKind::Stance, mechanics::GaitWindowKind::Cycle}) {
    int& count = kind == mechanics::GaitWindowKind::Stance ? stances : cycles;
    for (const auto& w : mechanics::gaitWindows(strikes, offs, kind)) {
      if (w.start < a.start || w.end > a.end) continue;
      double peak = 0;
      if (kind == mechanics::GaitWindowKind::Stance)
        for (const auto& c : e.contacts)
          if (c.strike == w.start) peak = c.peak;
      csv << fmt::format("{},{},{},{},{},{},{},{}\n", foot, body, mechanics::gaitWindowName(kind), ++count, num(w.start), num(w.end),
                         num(w.end - w.start), kind == mechanics::GaitWindowKind::Stance ? fmt::format("{:.1f}", peak) : std::string());
    }
  }
  std::string list;
  for (const auto& c : e.contacts)
    list += fmt::format("{}{}–{} s", list.empty() ? "" : ", ", std::isfinite(c.strike) ? fmt::format("{:.4f}", c.strike) : "(before the data)",
                        std::isfinite(c.off) ? fmt::format("{:.4f}", c.off) : "(after the data)");
  spdlog::info("{} foot ({}): {} contact{} ({}); {} stance{}, {} cycle{}{}", foot, body, e.contacts.size(), e.contacts.size() == 1 ? "" : "s", list,
               stances, stances == 1 ? "" : "s", cycles, cycles == 1 ? "" : "s",
               cycles == 0 ? " (a cycle needs two strikes of the foot on its plates)" : "");
}

int runEvents(const EventsArgs& a) {
  if (!a.out.empty()) {
    for (const auto& [input, flag] : {std::pair{&a.externalLoads, "--external-loads"}, {&a.grf, "--grf"}})
      if (!input->empty() && std::filesystem::weakly_canonical(a.out) == std::filesystem::weakly_canonical(*input))
        throw InputError(inputMessage(a.out, "--out", std::string("a file other than ") + flag));
    checkOutputPath(a.out, a.overwrite);
  }
  if (a.foot != "left" && a.foot != "right" && a.foot != "both") throw InputError(fmt::format("--foot '{}': expected left, right or both", a.foot));
  if (!(a.start < a.end)) throw InputError(fmt::format("--start/--end {} … {}: expected start < end", a.start, a.end));
  const io::ExternalLoads loads = io::readExternalLoads(a.externalLoads, a.grf.empty() ? std::nullopt : std::optional<std::string>(a.grf));
  for (const auto& w : loads.warnings) spdlog::warn("{}", w);
  const mechanics::GaitEventSettings settings{a.threshold, a.minDuration};
  std::ostringstream csv;
  csv << "foot,body,window,index,start,end,duration,peak_force\n";
  int feet = 0;
  std::string skipped;
  for (const auto& [foot, body] : {std::pair<std::string, std::string>{"left", a.leftBody}, {"right", a.rightBody}}) {
    if (a.foot != "both" && a.foot != foot) continue;
    const std::string who = fmt::format("{} foot ({})", foot, body);
    try {
      footRows(foot, body, mechanics::footEventsFromLoads(loads, body, settings, who), a, csv);
      ++feet;
    } catch (const InputError& x) {
      if (a.foot != "both") throw;  // the foot asked for: its error
      spdlog::warn("{}", x.what());
      skipped += std::string(skipped.empty() ? "" : "; ") + x.what();
    }
  }
  if (feet == 0) throw InputError(skipped);
  if (!a.out.empty()) {
    io::AtomicFile file(a.out);
    file.stream() << csv.str();
    file.commit();
  }
  fmt::print("{}", csv.str());
  if (!a.out.empty()) spdlog::info("wrote {}", a.out);
  return 0;
}

}  // namespace

Command addEvents(CLI::App& app) {
  auto a = std::make_shared<EventsArgs>();
  Command c;
  c.app = app.add_subcommand("events", "Gait events of a trial from its force plates: per foot strikes, offs, stance and cycle windows (.csv)");
  auto* cmd = c.app;
  cmd->add_option("--external-loads", a->externalLoads, "ExternalLoads .xml (which plates load which foot body)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--grf", a->grf, "Data file of the external loads, replacing the .xml's <datafile>")->check(CLI::ExistingFile);
  cmd->add_option("--threshold", a->threshold, "Vertical force of a loaded foot (N)")->capture_default_str()->check(finiteNumber());
  cmd->add_option("--min-duration", a->minDuration, "How long a threshold crossing must persist (s)")->capture_default_str()->check(nonNegativeNumber());
  cmd->add_option("--foot", a->foot, "left, right or both (both: a foot without plates is a warning)")->capture_default_str();
  cmd->add_option("--left-foot-body", a->leftBody, "Body of the left foot in the ExternalLoads")->capture_default_str();
  cmd->add_option("--right-foot-body", a->rightBody, "Body of the right foot in the ExternalLoads")->capture_default_str();
  cmd->add_option("--start", a->start, "Windows from this time on (s; e.g. the coordinates' first, as a study counts window_index)");
  cmd->add_option("--end", a->end, "Windows up to this time (s)");
  cmd->add_option("--out", a->out, "CSV file (foot,body,window,index,start,end,duration,peak_force)");
  cmd->add_flag("--overwrite", a->overwrite, "Replace an existing --out");
  c.run = [a] { return runEvents(*a); };
  return c;
}

}  // namespace myoknee::cli
