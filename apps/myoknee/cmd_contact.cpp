// myoknee contact: articular contact and ligament forces at given kinematics (no equilibrium:
// the coordinates are used as given), OpenSim JAM ForceReporter-like columns, and optional
// ParaView pressure maps (.vtp per frame + .pvd series).
#include "commands.h"
#include "joint_mechanics_outputs.h"

#include "myoknee/error.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/tissue/contact_stage.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <memory>

namespace myoknee::cli {

namespace {

struct ContactArgs {
  std::string model, coordinates, out, prefix;
  JointMechanicsOutputOptions outputs;  ///< --frame-pose, --vtp, --vtp-frame, --vtp-uncompressed
  double lowpass = -1;
  bool overwrite = false, quasiStatic = false;
};

int runContact(const ContactArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto spec = io::readOsim(a.model);
  for (const auto& w : spec.warnings) spdlog::debug("{}", w);
  const auto model = model::compile(spec);  // a missing contact mesh stops here, before any output
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  if (model->contacts().empty()) throw InputError(inputMessage(a.model, "ForceSet", "the model has no active contact force"));
  // q and q̇ at the file's rows, as OpenSim's AnalyzeTool derives them (quintic GCV splines of the
  // optionally low-passed coordinates): the speeds drive the ligament damping. Quasi-static (and
  // with fewer than the 6 rows a quintic spline needs): the file's values, zero speeds.
  const io::Table qt = io::readSto(a.coordinates);
  const bool quasiStatic = a.quasiStatic || qt.rows() < 6;
  if (quasiStatic && !a.quasiStatic)
    spdlog::warn("{}: {} rows, fewer than the 6 a quintic spline needs for speeds: quasi-static (no ligament damping)",
                 a.coordinates, qt.rows());
  mechanics::Trial kin;
  if (quasiStatic) {
    kin.time = qt.time;
    kin.q = mechanics::coordinatesFromTable(*model, qt);
    kin.qdot = Eigen::MatrixXd::Zero(kin.q.rows(), kin.q.cols());
  } else {
    mechanics::TrialSettings ts;
    ts.lowpassCutoff = a.lowpass;
    ts.times = qt.time;
    ts.inverseDynamics = ts.musclePaths = false;
    kin = mechanics::prepareTrial(*model, qt, nullptr, nullptr, ts);
  }
  const Eigen::Index nf = kin.frames();
  mechanics::JointMechanicsSettings js;
  js.ligamentDamping = !quasiStatic;

  // Every output path, checked before anything is written.
  const std::string prefix = outputPrefix(a.prefix, model->name(), a.model);
  const std::filesystem::path dir(a.out);
  const std::string contactFile = (dir / (prefix + "_contact.sto")).string();
  const std::string ligamentFile = (dir / (prefix + "_ligaments.sto")).string();
  io::OutputSet outputSet(a.overwrite);
  outputSet.folder(a.out);
  outputSet.add(contactFile);
  outputSet.add(ligamentFile);
  const std::string vtpFrame = a.outputs.vtpFrame.empty() ? std::string("ground") : a.outputs.vtpFrame;
  JointMechanicsOutputs jmOutputs(*model, a.outputs, a.outputs.vtp, vtpFrame, "--vtp-frame", a.out, prefix, outputSet, js);
  jmOutputs.addMapFiles(static_cast<int>(nf));

  // Contact and ligaments at every frame; pressure maps as the frames go.
  mechanics::JointMechanicsTables jm = mechanics::calcJointMechanics(*model, kin.time, kin.q, kin.qdot, js, [&](int f, const model::Data& data) {
    jmOutputs.writeFrame(f, kin.time[static_cast<size_t>(f)], data);
  });
  io::Table& contact = jm.contact;
  io::Table& ligaments = jm.ligaments;
  contact.name = "Contact forces (myoknee contact)";
  ligaments.name = "Ligament forces (myoknee contact)";
  const double maxForce = jm.maxContactForce;
  const std::string note = fmt::format("myoknee contact: model {}, coordinates {} (used as given; no equilibrium)", a.model,
                                       a.coordinates);
  contact.comments.insert(contact.comments.begin(), note);
  ligaments.comments = {note, quasiStatic ? "units: N, m, m/s; quasi-static (zero lengthening speed, no damping)"
                                            : fmt::format("units: N, m, m/s; speeds from quintic GCV splines of the coordinates{}",
                                                          a.lowpass >= 0 ? fmt::format(" low-passed at {} Hz", a.lowpass) : std::string())};
  io::writeSto(contact, outputSet.stage(contactFile));
  io::writeSto(ligaments, outputSet.stage(ligamentFile));
  if (!jmOutputs.framePoseFile().empty()) {
    jm.framePoses.comments.insert(jm.framePoses.comments.begin(), note);
    io::writeSto(jm.framePoses, outputSet.stage(jmOutputs.framePoseFile()));
  }
  jmOutputs.finish();
  outputSet.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {} ({} frames, {} contact pairs, max |F| {:.1f} N) and {} ({} ligaments){} in {:.2f} s", contactFile,
               nf, model->contacts().size(), maxForce, ligamentFile, model->ligaments().size(),
               jmOutputs.maps() ? " and the .vtp/.pvd pressure maps" : "", secs);
  return 0;
}

}  // namespace

Command addContact(CLI::App& app) {
  auto args = std::make_shared<ContactArgs>();
  Command c;
  c.app = app.add_subcommand("contact", "Articular contact and ligament forces at given kinematics (.sto; .vtp pressure maps)");
  auto* cmd = c.app;
  cmd->add_option("--model", args->model, "OpenSim model (.osim) with Smith2018ArticularContactForce")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--coordinates", args->coordinates, "Coordinates (.mot/.sto; degrees if the header says inDegrees=yes)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->add_option("--prefix", args->prefix, "File name prefix; default: the model name");
  cmd->add_option("--lowpass", args->lowpass, "Low-pass cut-off of the coordinates in Hz before the speeds (OpenSim's filter); negative: none");
  cmd->add_flag("--quasi-static", args->quasiStatic, "Zero speeds: no ligament damping");
  addJointMechanicsOutputOptions(cmd, args->outputs, "");
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args] { return runContact(*args); };
  return c;
}

}  // namespace myoknee::cli
