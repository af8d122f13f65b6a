// myoknee graft-knee: a template's 12-DoF knee (OpenSim JAM's knee_r/pf_r, patella, ligaments,
// springs, Smith2018 contact) placed on a target model's femur and tibia, registered onto the
// subject's own implant meshes and mirrored when the sides differ (mechanics/knee_graft.h); the
// grafted model written as an OpenSim 4 .osim with its meshes in a Geometry folder beside it and
// a report of what the graft did. Outputs are written together or not at all.
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/mesh.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/osim_graft.h"
#include "myoknee/io/output_set.h"
#include "myoknee/mechanics/knee_graft.h"
#include "myoknee/model/mesh_patch.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <sstream>

namespace myoknee::cli {
namespace {

namespace fs = std::filesystem;

struct GraftArgs {
  std::string templ, into, side, femoral, tibial, patellar, out, units = "m";
  std::vector<double> femoralPose, tibialPose;
  double patellaScale = 1, patchDistance = 0.003;
  bool overwrite = false, noBoneLength = false;
};

// An implant mesh in metres with its pose (6 numbers: translation [m], body-fixed XYZ [rad]).
mechanics::GraftImplant readImplant(const std::string& file, const std::vector<double>& pose, double unit, const char* option) {
  mechanics::GraftImplant g;
  if (file.empty()) return g;
  if (!fs::is_regular_file(file)) throw InputError(inputMessage(file, "", std::string("the ") + option + " mesh file (not found)"));
  const model::TriangleMesh raw = io::readMesh(file);
  g.mesh = model::mapMesh(raw, unit * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  g.mesh.source = file;
  g.file = file;
  double extent = 0;
  for (const auto& v : g.mesh.vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
  if (!(extent < 0.5))
    throw InputError(inputMessage(file, "", fmt::format("an implant mesh within 0.5 m of its origin in metres (it reaches {:.3g}; "
                                                        "a CAD mesh in mm needs --implant-units mm)", extent)));
  if (!pose.empty()) {
    if (pose.size() != 6) throw InputError(inputMessage(std::string("--") + option + "-pose", "", "six numbers: tx ty tz [m] rx ry rz [rad]"));
    g.translation = {pose[0], pose[1], pose[2]};
    g.orientation = {pose[3], pose[4], pose[5]};
  }
  return g;
}

std::string mm(const Eigen::Vector3d& v) { return fmt::format("({:.2f}, {:.2f}, {:.2f}) mm", 1e3 * v[0], 1e3 * v[1], 1e3 * v[2]); }

// The report of the graft, one finding a line (logged and written beside the model).
std::vector<std::string> reportLines(const mechanics::KneeGraft& g) {
  std::vector<std::string> out;
  const auto& r = g.report;
  const auto& s = g.spec;
  out.push_back(fmt::format("template {} (side {}) onto {} (side {}){}", s.templateFile, s.templateSide, s.targetFile, s.targetSide,
                            s.templateSide != s.targetSide ? ", mirrored across the sagittal plane" : ""));
  for (const auto* b : {&r.femur, &r.tibia})
    out.push_back(fmt::format("registration {} -> {}: scale {:.4f}, rotation {:.2f} deg, translation {}; ICP {} iterations{}, {} pairs, "
                              "distance mean {:.3f} / rms {:.3f} / max {:.3f} mm; shaft {:.1f} -> {:.1f} mm, far-end shift {}",
                              b->templateBody, b->targetBody, b->transform.scale, model::rotationAngle(b->transform.R) * kRadToDeg,
                              mm(b->transform.t), b->icp.iterations, b->icp.converged ? "" : " (not converged)", b->icp.pairs,
                              1e3 * b->icp.meanDistance, 1e3 * b->icp.rmsDistance, 1e3 * b->icp.maxDistance, 1e3 * b->templateLength,
                              1e3 * b->targetLength, mm(b->farShift)));
  out.push_back(fmt::format("default pose: the template insert's contact region ({} points) placed within rms {:.3f} / max {:.3f} mm",
                            r.poseFitPoints, 1e3 * r.poseFitRms, 1e3 * r.poseFitMax));
  for (const auto& p : r.patches)
    out.push_back(fmt::format("contact mesh {}: {}, {} triangles, {:.0f} mm^2, {} boundary edges{}", p.mesh, p.how, p.triangles, 1e6 * p.area,
                              p.boundaryEdges,
                              p.how == "template projected" ? fmt::format(", projected by mean {:.3f} / max {:.3f} mm", 1e3 * p.projectionMean,
                                                                          1e3 * p.projectionMax)
                                                            : ""));
  double lo = 1e9, hi = 0;
  for (size_t i = 0; i < r.ligaments.size(); ++i) {
    lo = std::min(lo, r.graftSlack[i] / r.templateSlack[i]);
    hi = std::max(hi, r.graftSlack[i] / r.templateSlack[i]);
  }
  if (!r.ligaments.empty())
    out.push_back(fmt::format("{} ligaments, slack lengths at the template's reference strains (default pose): graft/template {:.4f} .. {:.4f}",
                              r.ligaments.size(), lo, hi));
  for (const auto& m : s.reattachedMuscles)
    out.push_back(fmt::format("muscle {} re-attached to the patella as {}: path {:.4f} -> {:.4f} m at the reference pose, tendon slack "
                              "length {:.4f} -> {:.4f} m", m.name, m.templateMuscle, m.oldLength, m.newLength, m.oldTendonSlackLength,
                              m.newTendonSlackLength));
  for (const auto& [from, to] : s.renamedCoordinates) out.push_back(fmt::format("actuator coordinate {} -> {}", from, to));
  const auto list = [](const std::vector<std::string>& v) {
    std::string t;
    for (const auto& x : v) t += (t.empty() ? "" : ", ") + x;
    return t.empty() ? std::string("none") : t;
  };
  out.push_back("removed joints: " + list(s.removedJoints) + "; coordinates: " + list(s.removedCoordinates) + "; couplers: " +
                list(s.removedCouplers) + "; wrap objects: " + list(s.removedWrapObjects) + "; patella markers carried over: " +
                list(s.movedMarkers));
  out.push_back(fmt::format("removed knee elements: {} ligaments, {} springs, {} contacts, {} contact meshes, {} frames", s.removedLigaments.size(),
                            s.removedSprings.size(), s.removedContacts.size(), s.removedContactMeshes.size(), s.removedFrames.size()));
  return out;
}

int runGraft(const GraftArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  double unit = 1;
  if (a.units == "mm") unit = 1e-3;
  else if (a.units != "m") throw InputError(inputMessage("--implant-units", a.units, "m or mm"));
  const fs::path out(a.out);
  if (out.extension() != ".osim") throw InputError(inputMessage(a.out, "--out", "an .osim file name"));
  mechanics::KneeGraftOptions o;
  o.side = a.side;
  o.patellaScale = a.patellaScale;
  o.patchDistance = a.patchDistance;
  o.boneLengthCorrection = !a.noBoneLength;
  o.meshPrefix = out.stem().string();
  mechanics::normaliseSide(a.side);
  o.femoralComponent = readImplant(a.femoral, a.femoralPose, unit, "femoral-component");
  o.tibialInsert = readImplant(a.tibial, a.tibialPose, unit, "tibial-insert");
  o.patellarButton = readImplant(a.patellar, {}, unit, "patellar-button");

  const model::ModelSpec templ = io::readOsim(a.templ);
  const model::ModelSpec target = io::readOsim(a.into);
  const mechanics::KneeGraft graft = mechanics::graftKnee(templ, target, o);

  // Every output, checked before anything is written.
  io::OutputSet outputs(a.overwrite);
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  const fs::path geometry = dir / "Geometry";
  outputs.folder(geometry.string());
  outputs.add(a.out);
  const std::string reportFile = (dir / (out.stem().string() + "_graft_report.txt")).string();
  outputs.add(reportFile);
  for (const auto& m : graft.spec.meshFiles) outputs.add((geometry / m.file).string());

  const std::vector<std::string> lines = reportLines(graft);
  std::string note = fmt::format("myoknee graft-knee: the 12-DoF knee of {} on {} (side {})", a.templ, a.into, graft.spec.targetSide);
  for (const auto& l : lines) note += "\n  " + l;
  io::writeGraftedOsim(graft.spec, note, outputs.stage(a.out), dir.string());
  for (const auto& m : graft.spec.meshFiles) io::writeStl(*m.mesh, outputs.stage((geometry / m.file).string()));
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  {
    io::AtomicFile f(outputs.stage(reportFile));
    f.stream() << text;
    f.commit();
  }
  outputs.commit();
  for (const auto& l : lines) spdlog::info("{}", l);
  spdlog::info("wrote {} ({} meshes in {}), {} in {:.1f} s", a.out, graft.spec.meshFiles.size(), geometry.string(), reportFile,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace

Command addGraftKnee(CLI::App& app) {
  auto args = std::make_shared<GraftArgs>();
  Command c;
  c.app = app.add_subcommand("graft-knee",
                             "Put a template model's 12-DoF knee (6-DoF tibiofemoral and patellofemoral joints, patella, ligaments, springs, "
                             "Smith2018 contact) on a target model's femur and tibia, registered onto the subject's implant meshes");
  auto* cmd = c.app;
  cmd->add_option("--template", args->templ, "OpenSim 4 model with a 12-DoF knee (e.g. dm/DM.osim)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--into", args->into, "Target model (.osim, OpenSim 3.x or 4) whose femur_<side>/tibia_<side> get the knee")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--side", args->side, "The target knee: left or right (mirrored when the template's is the other)")->required();
  cmd->add_option("--femoral-component", args->femoral, "The subject's femoral component mesh (.stl/.vtp/.obj)")->required();
  cmd->add_option("--femoral-pose", args->femoralPose,
                  "Pose of the femoral component's mesh frame in femur_<side>: tx ty tz [m] rx ry rz [rad, body-fixed XYZ]; default 0")
      ->expected(6);
  cmd->add_option("--tibial-insert", args->tibial, "The subject's tibial insert mesh")->required();
  cmd->add_option("--tibial-pose", args->tibialPose, "Pose of the insert's mesh frame in tibia_<side> (as --femoral-pose)")->expected(6);
  cmd->add_option("--patellar-button", args->patellar,
                  "A patellar button contact patch in the template button's frame (after mirroring); default: the template's button");
  cmd->add_option("--implant-units", args->units, "Units of the implant meshes: m or mm")->capture_default_str();
  cmd->add_option("--patella-scale", args->patellaScale, "Size of the template's patella on the target")->capture_default_str()
      ->check(positiveNumber());
  cmd->add_option("--patch-distance", args->patchDistance,
                  "Subject femoral faces within this distance of the registered template patch form the contact mesh [m]")
      ->capture_default_str()->check(positiveNumber());
  cmd->add_flag("--no-bone-length-correction", args->noBoneLength,
                "Map every template point by the implant registration alone (no shift towards the target's hip and ankle centres)");
  cmd->add_option("--out", args->out, "The grafted model (.osim); its meshes go in a Geometry folder beside it")->required();
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args] { return runGraft(*args); };
  return c;
}

}  // namespace myoknee::cli
