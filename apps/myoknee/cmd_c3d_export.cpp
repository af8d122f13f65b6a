// myoknee c3d-export: a .c3d to <stem>.trc (markers), <stem>_grf.mot (force plates, OpenSim
// column names), <stem>_external_loads.xml (each loaded plate applied to the foot whose markers
// are nearer its centre of pressure, or as given) and <stem>_analog.sto or <stem>_emg.sto.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/c3d.h"
#include "myoknee/io/c3d_export.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/c3d_force_plates.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

namespace myoknee::cli {

namespace {

struct C3dExportArgs {
  std::string input, out, rotate = "none", unloaded = "zero";
  std::vector<std::string> emgChannels, plateFeet;
  std::string leftFoot = "calcn_l", rightFoot = "calcn_r";
  double fzThreshold = 10.0;
  bool negate = false, overwrite = false;
};

int runC3dExport(const C3dExportArgs& a) {
  namespace fs = std::filesystem;
  const Eigen::Matrix3d R = io::parseAxisRotation(a.rotate);
  io::ForcePlateOptions opt;
  opt.fzThreshold = a.fzThreshold;
  opt.negate = a.negate;
  if (a.unloaded == "centre") opt.unloaded = io::CopWhenUnloaded::Centre;
  else if (a.unloaded == "zero") opt.unloaded = io::CopWhenUnloaded::Zero;
  else if (a.unloaded == "nan")
    throw InputError("--cop-unloaded nan: OpenSim's Storage (ExternalLoads, the GUI) reads no NaN (it keeps one row and zeros from the "
                     "first); use zero (force, COP and free moment 0 below --fz-threshold) or centre");
  else throw InputError(fmt::format("--cop-unloaded '{}': expected zero or centre", a.unloaded));

  const std::string stem = fs::path(a.input).stem().string();
  const fs::path dir(a.out);
  const std::string trc = (dir / (stem + ".trc")).string();
  const std::string grf = (dir / (stem + "_grf.mot")).string();
  const std::string analog = (dir / (stem + (a.emgChannels.empty() ? "_analog.sto" : "_emg.sto"))).string();
  const std::string loadsXml = (dir / (stem + "_external_loads.xml")).string();
  io::OutputSet outputs(a.overwrite);
  outputs.folder(a.out);
  for (const auto& p : {trc, grf, analog, loadsXml}) outputs.add(p);
  // --plate-feet N=left|right|none: overrides of the assignment.
  std::vector<std::pair<int, std::string>> given;
  for (const auto& g : a.plateFeet) given.push_back(io::parsePlateFoot(g, "--plate-feet"));

  // Read and convert everything before writing anything, so bad input leaves no output.
  const io::C3dFile f = io::readC3d(a.input);
  const io::MarkerTable markers = io::c3dMarkerTable(f, R);
  const auto plates = io::calcForcePlateLoads(f, opt);
  io::Table forces = io::c3dGrfTable(f, plates, R);
  forces.name = stem + "_grf";
  forces.comments.push_back(fmt::format("myoknee c3d-export {}: rotation {}, |Fz| threshold {} N (below it: {})", a.input, a.rotate,
                                        a.fzThreshold, a.unloaded == "zero" ? "all zeros" : "COP at the plate centre"));
  io::Table channels = io::c3dAnalogTable(f, a.emgChannels);
  channels.name = stem + (a.emgChannels.empty() ? "_analog" : "_emg");

  std::vector<io::PlateFootAssignment> feet = io::assignPlatesToFeet(f, plates, a.fzThreshold);
  for (const auto& [plate, side] : given) {
    if (plate > static_cast<int>(feet.size()))
      throw InputError(fmt::format("--plate-feet {}={}: the file has {} force plates", plate, side, feet.size()));
    auto& p = feet[static_cast<size_t>(plate - 1)];
    p.side = side == "none" ? "" : side;
    p.note = "as given by --plate-feet";
  }

  io::writeTrc(markers, outputs.stage(trc), "mm");
  const bool writeGrf = !plates.empty();
  if (writeGrf) {
    io::writeSto(forces, outputs.stage(grf));
    io::writeExternalLoads(io::externalLoadsForPlates(feet, a.leftFoot, a.rightFoot), outputs.stage(loadsXml),
                           fs::path(grf).filename().string());
  } else {
    outputs.skip(grf);
    outputs.skip(loadsXml);
  }
  const bool writeAnalog = !channels.labels.empty();
  if (writeAnalog) io::writeSto(channels, outputs.stage(analog));
  else outputs.skip(analog);
  outputs.commit();

  std::cout << fmt::format("{}: c3d frames {}–{} ({} frames, {} Hz), {} markers ({}), {} analog channels at {} Hz, {} force plates, {} events\n",
                           a.input, f.firstFrame, f.lastFrame, f.numFrames(), f.pointRate, f.pointLabels.size(), f.pointUnits,
                           f.analogLabels.size(), f.analogRate, f.plates.size(), f.events.size());
  // Events in the files' time (t = 0 at the first frame), c3d's own time (frame 1 at 0 s) beside.
  const double fileZero = (f.firstFrame - 1) / f.pointRate;
  for (const auto& e : f.events)
    std::cout << fmt::format("  event {} {} at {:.4f} s (c3d time {:.4f} s, frame 1 at 0 s)\n", e.context, e.label, e.time - fileZero, e.time);
  for (const auto& p : feet)
    std::cout << fmt::format("  plate {}: {}{}\n", p.plate,
                             p.side.empty() ? std::string("not applied") : fmt::format("{} foot ({})", p.side, p.side == "left" ? a.leftFoot : a.rightFoot),
                             p.note.empty() ? fmt::format(" — COP {:.3f} m from its markers (median), {} loaded frames", p.medianDistance, p.loadedFrames)
                                            : " — " + p.note);
  std::cout << fmt::format("wrote {}{}{} (t = 0 at c3d frame {}, the .trc's OrigDataStartFrame)\n", trc, writeGrf ? ", " + grf + ", " + loadsXml : std::string(),
                           writeAnalog ? ", " + analog : std::string(), f.firstFrame);
  return 0;
}

}  // namespace

Command addC3dExport(CLI::App& app) {
  auto args = std::make_shared<C3dExportArgs>();
  Command c;
  c.app = app.add_subcommand("c3d-export", "Export a .c3d to .trc markers, a GRF .mot (OpenSim names) and analog/EMG .sto");
  auto* cmd = c.app;
  cmd->add_option("input", args->input, "C3D file (Intel byte order, float or integer)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "Output folder")->required();
  cmd->add_option("--rotate", args->rotate,
                  "Lab → output axes: none, yup (x,z,-y) or three signed lab axes, e.g. --rotate=-x,z,y (the ps trc/grf frame)");
  cmd->add_option("--emg-channels", args->emgChannels, "Analog channels to export (by label) to <stem>_emg.sto; default: all to <stem>_analog.sto");
  cmd->add_option("--fz-threshold", args->fzThreshold, "Vertical force (N) below which the COP is not computed");
  cmd->add_option("--cop-unloaded", args->unloaded, "Below the threshold: zero (force, COP and free moment; default) or centre (COP at the plate centre, as ps/grf)")->capture_default_str();
  cmd->add_option("--left-foot-body", args->leftFoot, "Left foot body of the ExternalLoads (default calcn_l)");
  cmd->add_option("--right-foot-body", args->rightFoot, "Right foot body of the ExternalLoads (default calcn_r)");
  cmd->add_option("--plate-feet", args->plateFeet, "Plate → foot, overriding the COP/foot-marker assignment: N=left, N=right or N=none");
  cmd->add_flag("--negate-forces", args->negate, "The plate channels hold the load on the plate, not on the subject (non-Nexus files)");
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args] { return runC3dExport(*args); };
  return c;
}

}  // namespace myoknee::cli
