// myoknee: the command-line tool. One subcommand per job; each has --help.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/emg_map.h"
#include "myoknee/io/external_loads.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/path_names.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/external_loads.h"
#include "myoknee/model/model.h"
#include "myoknee/version.h"

#include <fmt/format.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <set>
#include <vector>

namespace myoknee::cli {

namespace {

/// The log: on stderr (results go to stdout and files), each warning once per run however many
/// stages meet it (a model's warnings when a study compiles it per trial).
class OncePerRunSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  OncePerRunSink() : out_(std::make_shared<spdlog::sinks::stderr_color_sink_mt>()) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& m) override {
    if (m.level >= spdlog::level::warn && !seen_.emplace(m.payload.data(), m.payload.size()).second) return;
    out_->log(m);
  }
  void flush_() override { out_->flush(); }
  void set_pattern_(const std::string& pattern) override { out_->set_pattern(pattern); }
  void set_formatter_(std::unique_ptr<spdlog::formatter> f) override { out_->set_formatter(std::move(f)); }

 private:
  std::shared_ptr<spdlog::sinks::sink> out_;
  std::set<std::string> seen_;
};

CLI::Validator numberCheck(const std::string& what, bool (*ok)(double)) {
  return CLI::Validator(
      [what, ok](std::string& text) -> std::string {
        double v = 0;
        size_t used = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != text.size() || used == 0 || !ok(v)) return "expected " + what + ", got '" + text + "'";
        return std::string();
      },
      "NUMBER");
}
}  // namespace

CLI::Validator positiveNumber() {
  return numberCheck("a number > 0", [](double v) { return std::isfinite(v) && v > 0; });
}
CLI::Validator nonNegativeNumber() {
  return numberCheck("a number >= 0", [](double v) { return std::isfinite(v) && v >= 0; });
}
CLI::Validator finiteNumber() {
  return numberCheck("a finite number", [](double v) { return std::isfinite(v); });
}

namespace {
/// --lowpass of every subcommand: a cut-off in Hz, or a negative number for none (0 Hz would
/// filter the whole signal away; NaN would reach the spline fit).
CLI::Validator lowpassCutoff() {
  return numberCheck("a cut-off in Hz > 0, or a negative number for no low-pass", [](double v) { return std::isfinite(v) && v != 0; });
}
/// --prefix of every subcommand: one file name part (io/path_names.h), never a path.
CLI::Validator fileNamePart() {
  return CLI::Validator([](std::string& text) { return io::pathNameMessage(text, ""); }, "NAME");
}
}  // namespace

std::string lowpassText(double cutoff) {
  return cutoff >= 0 ? fmt::format("low-pass {:g} Hz{}", cutoff, cutoff == kDefaultLowpass ? " (the default)" : "")
                     : std::string("no low-pass");
}

double runBytesPerFrame(const model::Model& model) {
  const double values = 4.0 * model.numCoordinates() + 5.0 * static_cast<double>(model.muscles().size()) +
                        2.0 * static_cast<double>(model.ligaments().size()) + 40.0 * static_cast<double>(model.contacts().size());
  return 3 * 8 * values;
}

std::string outputPrefix(const std::string& flag, const std::string& modelName, const std::string& modelFile) {
  if (!flag.empty()) return flag;
  io::requirePathName(modelName, "model name (the default --prefix; pass --prefix to choose another)", modelFile, "Model");
  return modelName;
}

void checkOutputPath(const std::string& path, bool overwrite) {
  io::cleanStaleTemporaries(path);
  if (!overwrite && std::filesystem::exists(path))
    throw InputError(inputMessage(path, "", "output exists; pass --overwrite to replace it"));
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::exists(parent))
    throw InputError(inputMessage(path, "", "output folder " + parent.string() + " does not exist"));
  io::requireWritableFolder(parent.string(), path);
}

io::Table rowsBetween(const io::Table& t, double start, double end, const std::string& what) {
  io::Table out = t;
  out.time.clear();
  std::vector<Eigen::Index> keep;
  for (std::size_t k = 0; k < t.time.size(); ++k)
    if (t.time[k] >= start - 1e-9 && t.time[k] <= end + 1e-9) keep.push_back(static_cast<Eigen::Index>(k)), out.time.push_back(t.time[k]);
  out.data.resize(static_cast<Eigen::Index>(keep.size()), t.data.cols());
  for (std::size_t k = 0; k < keep.size(); ++k) out.data.row(static_cast<Eigen::Index>(k)) = t.data.row(keep[k]);
  if (out.time.size() < 2)
    throw InputError(inputMessage(t.source, fmt::format("{} {} … {} s", what, start, end),
                                  fmt::format("at least two rows in the window (the file covers {} … {} s)", t.time.front(), t.time.back())));
  return out;
}

std::unique_ptr<mechanics::ExternalLoadSet> readExternalLoadSet(const model::Model& model, const std::string& xml,
                                                                const std::string& grf) {
  if (xml.empty()) {
    if (!grf.empty()) throw InputError("--grf " + grf + ": replaces the data file of --external-loads, which was not given");
    return nullptr;
  }
  const io::ExternalLoads ext = io::readExternalLoads(xml, grf.empty() ? std::nullopt : std::optional<std::string>(grf));
  for (const auto& w : ext.warnings) spdlog::warn("{}", w);
  return std::make_unique<mechanics::ExternalLoadSet>(model, ext);
}

io::Table readMuscleExcitations(const std::string& emgFile, const std::string& mapFile, const model::Model& model) {
  std::vector<std::string> muscles, warnings;
  for (const auto& m : model.muscles()) muscles.push_back(m.name);
  io::Table out = io::readMuscleExcitations(emgFile, mapFile, muscles, warnings);
  for (const auto& w : warnings) spdlog::warn("{}", w);
  return out;
}

std::string filesystemMessage(const std::filesystem::filesystem_error& e) {
  // what() reads "filesystem error: cannot create directories: Not a directory [path]": the operation.
  std::string op = e.what();
  if (op.rfind("filesystem error: ", 0) == 0) op = op.substr(18);
  if (const auto at = op.find(" ["); at != std::string::npos) op = op.substr(0, at);
  const std::string path = e.path1().empty() ? std::string() : e.path1().string();
  return inputMessage(io::finalName(path), "", op);
}

}  // namespace myoknee::cli

int main(int argc, char** argv) {
  using namespace myoknee::cli;
  CLI::App app{"myoknee: EMG-assisted 12-DoF knee musculoskeletal simulation (OpenSim files in and out)"};
  app.set_version_flag("--version", myoknee::writtenBy());
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log details of each stage");

  std::vector<Command> commands{addInspect(app), addInverseKinematics(app), addInverseDynamics(app), addDemo(app),
                                addEmg(app), addC3dExport(app), addMuscles(app), addStaticOptimization(app),
                                addJointContactForce(app), addScore(app), addEmgAssisted(app), addContact(app),
                                addPassiveFlexion(app),      addCoupleKnee(app),  addComak(app),       addStats(app),
                                addReport(app),              addStudy(app),       addRun(app),      addCalibrate(app), addScale(app),
                                addEvents(app),               addGraftKnee(app), addCycleKinematics(app)};
  // Options that mean the same in every subcommand are checked by one rule each.
  for (const auto& c : commands) {
    if (CLI::Option* o = c.app->get_option_no_throw("--prefix")) o->check(fileNamePart());
    if (CLI::Option* o = c.app->get_option_no_throw("--lowpass")) o->check(lowpassCutoff());
    if (CLI::Option* o = c.app->get_option_no_throw("--step")) o->check(nonNegativeNumber());
  }
  // Command-line errors are bad input like any other: "myoknee <sub>: error: …" and exit 2
  // (CLI11's own exit codes 104–109 are not used); --help and --version exit 0 as CLI11 prints them.
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string sub;
    for (int i = 1; i < argc && sub.empty(); ++i)
      for (const auto& c : commands)
        if (c.app->get_name() == argv[i]) sub = c.app->get_name();
    std::cerr << "myoknee" << (sub.empty() ? "" : " " + sub) << ": error: " << e.what() << "\n"
              << "run 'myoknee" << (sub.empty() ? "" : " " + sub) << " --help' for the options\n";
    return 2;
  }
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("myoknee", std::make_shared<OncePerRunSink>()));
  spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info);
  spdlog::set_pattern("[%l] %v");

  for (auto& c : commands) {
    if (!c.app->parsed()) continue;
    try {
      return c.run();
    } catch (const myoknee::InputError& e) {
      std::cerr << "myoknee " << c.app->get_name() << ": error: " << e.what() << "\n";
      return 2;
    } catch (const std::filesystem::filesystem_error& e) {
      // A folder that cannot be created or written (permissions, a file where a folder should be,
      // a full disk) is the user's to fix, like bad input: the path and the reason, exit 2.
      std::cerr << "myoknee " << c.app->get_name() << ": error: " << filesystemMessage(e) << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "myoknee " << c.app->get_name() << ": internal error: " << e.what() << "\n";
      return 3;
    }
  }
  return 1;
}
