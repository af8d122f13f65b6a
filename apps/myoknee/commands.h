// The subcommands of the myoknee tool. Each lives in its own cmd_<name>.cpp and registers
// itself on the app; run() of a subcommand throws myoknee::InputError for bad input, which
// main() reports as "myoknee <cmd>: error: <message>" with exit code 2.
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace myoknee {
struct Table;
}
namespace myoknee::model {
class Model;
}
namespace myoknee::mechanics {
class ExternalLoadSet;
}

namespace myoknee::cli {

/// What a subcommand needs from main(): its CLI11 sub-app, and the action to run once parsed.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command addInspect(CLI::App& app);
Command addInverseKinematics(CLI::App& app);
Command addInverseDynamics(CLI::App& app);
Command addDemo(CLI::App& app);
Command addEmg(CLI::App& app);
Command addC3dExport(CLI::App& app);
Command addMuscles(CLI::App& app);
Command addStaticOptimization(CLI::App& app);
Command addJointContactForce(CLI::App& app);
Command addScore(CLI::App& app);
Command addEmgAssisted(CLI::App& app);
Command addContact(CLI::App& app);
Command addPassiveFlexion(CLI::App& app);
Command addCoupleKnee(CLI::App& app);
Command addComak(CLI::App& app);
Command addCalibrate(CLI::App& app);
Command addScale(CLI::App& app);
Command addGraftKnee(CLI::App& app);
Command addStudy(CLI::App& app);
Command addRun(CLI::App& app);
Command addStats(CLI::App& app);
Command addReport(CLI::App& app);
Command addEvents(CLI::App& app);

/// CLI11 checks of a number option with plain messages (CLI11's own ranges print the limits of a
/// double): "expected a number > 0" / "expected a number ≥ 0" / "expected a finite number".
CLI::Validator positiveNumber();
CLI::Validator nonNegativeNumber();
CLI::Validator finiteNumber();

/// "<path>: <operation>: <reason>" for a file system error (a folder that cannot be created or
/// written, a full disk), its temporary paths named by their final ones: main() prints it, exit 2.
std::string filesystemMessage(const std::filesystem::filesystem_error& e);

/// The --lowpass default of id, so, jcf and emg-assisted [Hz]: OpenSim's filter of the
/// coordinates at 6 Hz, as gait analyses (and the ps data's load kinematics) use.
inline constexpr double kDefaultLowpass = 6.0;
/// "low-pass 6 Hz" or "no low-pass" (a negative cut-off), for every output header and log.
std::string lowpassText(double cutoff);

/// The file name prefix of a command's outputs: --prefix (`flag`, checked by main() as a file name
/// part), else the model's name read from `modelFile`, which must be one (io/path_names.h; a
/// model named "../x" stops the run, naming the model file, before anything is written).
std::string outputPrefix(const std::string& flag, const std::string& modelName, const std::string& modelFile);

/// What a solver run keeps per frame, for requireRunMemory (bounds.h): the values a frame's outputs
/// hold (each coordinate's value, speed, acceleration and force; each muscle's excitation,
/// activation, force, length and speed; each ligament's force and length; each contact's forces,
/// moments and centres), 8 bytes each, three times over (solver result, output table, text).
double runBytesPerFrame(const model::Model& model);

/// Refuses to overwrite an existing output unless `overwrite` (the --overwrite flag) is set:
/// nothing the user had is replaced without being asked. Throws InputError.
void checkOutputPath(const std::string& path, bool overwrite);

/// The rows of `t` with start ≤ time ≤ end (--start/--end, named by `what` in the message);
/// throws InputError when fewer than two remain.
Table rowsBetween(const Table& t, double start, double end, const std::string& what = "--start/--end");

/// The --external-loads file (with the optional --grf data file replacing its datafile) bound to
/// the model, its reader's warnings logged; null when `xml` is empty. Throws InputError.
std::unique_ptr<mechanics::ExternalLoadSet> readExternalLoadSet(const model::Model& model, const std::string& xml,
                                                                const std::string& grf);

}  // namespace myoknee::cli

namespace myoknee::cli {

/// io::readMuscleExcitations for the model's muscles, its warnings logged.
Table readMuscleExcitations(const std::string& emg, const std::string& map, const model::Model& model);

}  // namespace myoknee::cli
