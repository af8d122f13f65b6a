// myoknee emg: EMG → normalised per-muscle excitations (.sto), for the EMG-assisted solutions.
#include "commands.h"

#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_export.h"

#include "myoknee/error.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/table.h"
#include "myoknee/signal/emg.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

namespace myoknee::cli {

namespace {

struct EmgArgs {
  std::string emg, c3d, map, model, times, out;
  double timeShift = 0.0;
  std::vector<std::string> mvc;
  std::vector<double> bandpass{30.0, 300.0};
  double notch = 50.0, notchQ = 30.0, lowpass = 6.0;
  int bandOrder = 4, lowpassOrder = 4;
  bool raw = false, envelope = false, mvcOnly = false, overwrite = false, noClamp = false;
};

int runEmg(const EmgArgs& a) {
  checkOutputPath(a.out, a.overwrite);
  if (a.raw == a.envelope) throw InputError("say what the EMG file holds: --raw (run the filters) or --envelope (already envelopes)");
  const auto t0 = std::chrono::steady_clock::now();
  signal::EmgSettings s;
  s.raw = a.raw;
  s.bandLow = a.bandpass.at(0);
  s.bandHigh = a.bandpass.at(1);
  s.bandOrder = a.bandOrder;
  s.notch = a.notch;
  s.notchQ = a.notchQ;
  s.lowpass = a.lowpass;
  s.lowpassOrder = a.lowpassOrder;
  s.trialInMaximum = !a.mvcOnly;
  s.clamp = !a.noClamp;
  if (a.mvcOnly && a.mvc.empty()) throw InputError("--mvc-only needs at least one --mvc recording");

  const io::EmgMap map = io::readEmgMap(a.map);
  // EMG from a .sto/.mot or from the analog channels of a .c3d (the mapped channels, by label).
  // NaN is admitted by the .sto reader so that the pipeline can name the channel and time.
  auto readEmg = [&](const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    io::Table t = ext == ".c3d" ? io::c3dAnalogTable(io::readC3d(path), map.channels()) : io::readSto(path, true);
    // Named by the file (the summary's "where", the output's name <stem>_excitations).
    t.source = path;
    if (ext == ".c3d") t.name = std::filesystem::path(path).stem().string();
    for (double& time : t.time) time += a.timeShift;
    return t;
  };
  if (a.emg.empty() == a.c3d.empty()) throw InputError("give the trial's EMG as exactly one of --emg FILE.sto or --c3d FILE.c3d");
  const io::Table trial = readEmg(a.emg.empty() ? a.c3d : a.emg);
  std::vector<io::Table> mvc;
  for (const auto& m : a.mvc) mvc.push_back(readEmg(m));
  std::vector<std::string> muscles;
  if (!a.model.empty())
    for (const auto& m : io::readOsim(a.model).muscles) muscles.push_back(m.name);
  std::unique_ptr<io::Table> times;
  if (!a.times.empty()) times = std::make_unique<io::Table>(io::readSto(a.times));

  const signal::EmgExcitations r = signal::calcExcitations(trial, mvc, map, muscles, times ? &times->time : nullptr, s);
  io::Table out = r.excitations;
  out.comments.push_back(a.raw ? fmt::format("myoknee emg: {}; band-pass {}–{} Hz (order {}), notch {}, full-wave rectification, "
                                             "low-pass {} Hz (order {}), all zero-phase (SciPy sosfiltfilt)",
                                             a.emg, s.bandLow, s.bandHigh, s.bandOrder,
                                             s.notch == 0.0 ? std::string("none") : fmt::format("{} Hz (Q {})", s.notch, s.notchQ),
                                             s.lowpass, s.lowpassOrder)
                               : fmt::format("myoknee emg: {}; envelopes as given", a.emg));
  std::string maxima;
  for (size_t c = 0; c < r.channels.size(); ++c) maxima += fmt::format("{} {} {:.9g}", c == 0 ? ":" : ",", r.channels[c], r.maxima[c]);
  out.comments.push_back("normalised by the per-channel maxima" + maxima);
  // Muscles without EMG on the sides the map covers (suffix _l/_r); the other side's only counted.
  auto sideOf = [](const std::string& m) { return m.size() > 2 && m[m.size() - 2] == '_' ? m.back() : '\0'; };
  std::string mappedSides;
  for (const auto& e : map.entries)
    if (mappedSides.find(sideOf(e.muscle)) == std::string::npos) mappedSides += sideOf(e.muscle);
  std::vector<std::string> without;
  size_t otherSide = 0;
  for (const auto& m : r.musclesWithoutEmg) {
    if (sideOf(m) == '\0' || mappedSides.find(sideOf(m)) != std::string::npos) without.push_back(m);
    else ++otherSide;
  }
  const std::string otherText = otherSide ? fmt::format(" (and {} muscles of the side without EMG)", otherSide) : std::string();
  if (!muscles.empty())
    out.comments.push_back(fmt::format("model {}: {} muscles without EMG{}: {}", a.model, without.size(), otherText, fmt::join(without, " ")));
  io::writeSto(out, a.out);

  std::cout << fmt::format("channels ({}), normalisation maximum and where it occurred:\n", r.channels.size());
  for (size_t c = 0; c < r.channels.size(); ++c) std::cout << fmt::format("  {:<16} {:<14.6g} {}\n", r.channels[c], r.maxima[c], r.maximumFrom[c]);
  std::cout << fmt::format("muscles with EMG: {}\n", out.labels.size());
  if (!muscles.empty()) {
    std::cout << fmt::format("muscles without EMG: {}{}\n", without.size(), otherText);
    for (const auto& m : without) std::cout << "  " << m << "\n";
  }
  for (const auto& w : r.warnings) spdlog::warn("{}", w);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {} ({} frames × {} muscles, range [{:.4g}, {:.4g}]) in {:.3f} s", a.out, out.rows(), out.labels.size(), r.smallest,
               r.largest, secs);
  return 0;
}

}  // namespace

Command addEmg(CLI::App& app) {
  auto args = std::make_shared<EmgArgs>();
  Command c;
  c.app = app.add_subcommand("emg",
                             "EMG → per-muscle excitations (.sto): band-pass, notch, rectification, 6 Hz envelope, normalisation "
                             "to the per-channel maximum, resampling, channel → muscle map; from a .sto or a .c3d");
  auto* cmd = c.app;
  cmd->add_option("--emg", args->emg, "EMG of the trial (.sto/.mot: time + one column per channel)")->check(CLI::ExistingFile);
  cmd->add_option("--c3d", args->c3d, "EMG of the trial from a .c3d: the analog channels named in the map (t = 0 at its first frame)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--mvc", args->mvc, "MVC recordings (.sto/.mot or .c3d, same channels), processed alike, for the maxima")
      ->check(CLI::ExistingFile);
  cmd->add_option("--time-shift", args->timeShift,
                  "Seconds added to the EMG times (e.g. to put t = 0 at the first frame of a cropped .trc)")->capture_default_str();
  cmd->add_option("--map", args->map, "Channel → muscle map (.csv with columns emg_channel,muscle)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--model", args->model, "OpenSim model (.osim): check the mapped muscles and list those without EMG")->check(CLI::ExistingFile);
  cmd->add_option("--times", args->times, "Resample to the time base of this file (.mot/.sto, e.g. the IK coordinates)")->check(CLI::ExistingFile);
  cmd->add_option("--bandpass", args->bandpass, "Band-pass edges in Hz (raw EMG)")->expected(2)->capture_default_str();
  cmd->add_option("--bandpass-order", args->bandOrder, "Butterworth prototype order of the band-pass (2×order poles)")->capture_default_str();
  cmd->add_option("--notch", args->notch, "Mains notch in Hz: 50, 60 or 0 (none)")->check(CLI::IsMember({0.0, 50.0, 60.0}))->capture_default_str();
  cmd->add_option("--notch-q", args->notchQ, "Quality factor of the notch (f0 / bandwidth)")->capture_default_str();
  cmd->add_option("--lowpass", args->lowpass, "Envelope low-pass cut-off in Hz")->capture_default_str();
  cmd->add_option("--lowpass-order", args->lowpassOrder, "Butterworth order of the envelope low-pass")->capture_default_str();
  auto* raw = cmd->add_flag("--raw", args->raw, "The EMG is raw: run band-pass, notch, rectification and low-pass");
  auto* env = cmd->add_flag("--envelope", args->envelope, "The EMG is already envelopes: only normalise, resample and map");
  raw->excludes(env);
  cmd->add_flag("--mvc-only", args->mvcOnly, "Normalise by the MVC maxima alone (values above 1 are clamped and reported)");
  cmd->add_flag("--no-clamp", args->noClamp, "Keep normalised values outside [0, 1] as computed (still reported)");
  cmd->add_option("--out", args->out, "Output excitations (.sto, one column per mapped muscle)")->required();
  cmd->add_flag("--overwrite", args->overwrite, "Replace an existing output file");
  c.run = [args] { return runEmg(*args); };
  return c;
}

}  // namespace myoknee::cli
