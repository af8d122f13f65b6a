// myoknee muscles: muscle–tendon lengths, lengthening speeds and moment arms of a trial, written
// as OpenSim's MuscleAnalysis writes them (<prefix>_MuscleAnalysis_Length.sto and
// <prefix>_MuscleAnalysis_MomentArm_<coordinate>.sto, columns time + muscle names).
#include "commands.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/output_set.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/path_names.h"
#include "myoknee/io/table.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/mechanics/trial.h"
#include "myoknee/muscle/path_surrogate.h"
#include "myoknee/muscle/path_trial.h"
#include "myoknee/signal/opensim_filter.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <memory>

namespace myoknee::cli {

namespace {

struct MusclesArgs {
  std::string model, coordinates, out, prefix;
  double lowpass = -1;
  bool overwrite = false;
  bool surrogate = false;
};

/// The surrogate fit report: per muscle its coordinates, degree, terms and errors (mm; translational
/// −∂L/∂q dimensionless) on held-out samples and at the trial frames.
void writeSurrogateReport(const model::Model& model, const muscle::MusclePathSurrogates& s, const std::string& path) {
  io::AtomicFile file(path);
  auto& out = file.stream();
  out << "muscle,coordinates,degree,terms,heldout_length_rms_mm,heldout_length_max_mm,heldout_moment_arm_rms_mm,"
         "heldout_moment_arm_max_mm,heldout_translational_rms,frames_length_max_mm,frames_moment_arm_max_mm\n";
  for (size_t m = 0; m < s.paths.size(); ++m) {
    const auto& p = s.paths[m];
    std::string coords;
    for (auto c : p.coordinates) coords += (coords.empty() ? "" : " ") + model.coordinate(c).name;
    out << fmt::format("{},{},{},{},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g}\n", model.muscles()[m].name, coords,
                       p.degree, p.numTerms(), 1e3 * p.validation.lengthRms, 1e3 * p.validation.lengthMax,
                       1e3 * p.validation.momentArmRms, 1e3 * p.validation.momentArmMax, p.validation.translationalRms,
                       1e3 * p.atFrames.lengthMax, 1e3 * p.atFrames.momentArmMax);
  }
  file.commit();
}

io::Table musclesTable(const model::Model& model, const std::vector<double>& time, const Eigen::MatrixXd& values,
                       const std::string& name) {
  io::Table t;
  t.name = name;
  t.inDegrees = false;
  for (const auto& m : model.muscles()) t.labels.push_back(m.name);
  t.time = time;
  t.data = values;
  return t;
}

int runMuscles(const MusclesArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  // The folder is checked now; the file names (one per spanned coordinate) are known after the paths.
  io::OutputSet outputs(a.overwrite);
  outputs.folder(a.out);
  const auto spec = io::readOsim(a.model);
  const auto model = model::compile(spec, model::CompileOptions::withoutContact());
  for (const auto& w : model->warnings()) spdlog::warn("{}", w);
  if (model->muscles().empty()) throw InputError(inputMessage(a.model, "ForceSet", "the model has no muscles"));
  const io::Table qt = io::readSto(a.coordinates);
  mechanics::requireSplineRows(qt);
  const Eigen::MatrixXd q = mechanics::coordinatesFromTable(*model, qt);
  // Speeds as OpenSim's AnalyzeTool gets them: (optionally low-passed) quintic GCV splines.
  signal::requireLowpassCutoff(a.lowpass, qt.time, a.coordinates);
  const signal::SplinedKinematics k = signal::splineKinematicsLikeOpenSim(qt.time, q, a.lowpass, qt.time);

  model::Data data(*model);
  const muscle::MusclePathTrial trial = muscle::calcMusclePathTrial(*model, data, k.q, k.qdot);

  const std::string prefix = outputPrefix(a.prefix, model->name(), a.model);
  const std::filesystem::path dir(a.out);
  std::vector<std::pair<std::string, io::Table>> files;
  files.emplace_back(prefix + "_MuscleAnalysis_Length.sto", musclesTable(*model, qt.time, trial.length, "Length"));
  files.emplace_back(prefix + "_MuscleAnalysis_LengtheningSpeed.sto",
                     musclesTable(*model, qt.time, trial.lengtheningSpeed, "LengtheningSpeed"));
  for (size_t c = 0; c < trial.coordinates.size(); ++c) {
    const std::string cname = model->coordinate(trial.coordinates[c]).name;
    io::requirePathName(cname, "coordinate name (in the MomentArm file's name)", a.model);
    files.emplace_back(prefix + "_MuscleAnalysis_MomentArm_" + cname + ".sto",
                       musclesTable(*model, qt.time, trial.momentArm[c], "MomentArm_" + cname));
  }
  const std::string surrogateReport = (dir / (prefix + "_PathSurrogate_fit.csv")).string();
  for (const auto& f : files) outputs.add((dir / f.first).string());
  if (a.surrogate) outputs.add(surrogateReport);
  for (auto& f : files) {
    f.second.comments.push_back(fmt::format("myoknee muscles: model {}, coordinates {}, low-pass {}", a.model, a.coordinates,
                                            a.lowpass >= 0 ? fmt::format("{} Hz", a.lowpass) : std::string("none")));
    io::writeSto(f.second, outputs.stage((dir / f.first).string()));
  }
  if (a.surrogate) {
    const muscle::MusclePathSurrogates s = muscle::fitMusclePathSurrogates(*model, data, k.q);
    writeSurrogateReport(*model, s, outputs.stage(surrogateReport));
    double worst = 0;
    std::string worstName;
    for (size_t m = 0; m < s.paths.size(); ++m)
      if (s.paths[m].validation.lengthRms > worst) {
        worst = s.paths[m].validation.lengthRms;
        worstName = model->muscles()[m].name;
      }
    spdlog::info("path surrogates fitted from {} exact samples; worst held-out length RMS {:.3f} mm ({}); report {}",
                 s.samples, 1e3 * worst, worstName, surrogateReport);
  }
  outputs.commit();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {} files to {} ({} frames × {} muscles, {} coordinates spanned; a wrap active in {} frames) in {:.2f} s",
               files.size(), a.out, q.rows(), model->muscles().size(), trial.coordinates.size(), trial.framesWithWrap, secs);
  return 0;
}

}  // namespace

Command addMuscles(CLI::App& app) {
  auto args = std::make_shared<MusclesArgs>();
  Command c;
  c.app = app.add_subcommand("muscles", "Muscle–tendon lengths, lengthening speeds and moment arms (OpenSim MuscleAnalysis files)");
  auto* cmd = c.app;
  cmd->add_option("--model", args->model, "OpenSim model (.osim)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--coordinates", args->coordinates, "Coordinates (.mot/.sto; degrees if the header says inDegrees=yes)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->add_option("--prefix", args->prefix, "File name prefix (OpenSim's analysis name); default: the model name");
  cmd->add_option("--lowpass", args->lowpass, "Low-pass cut-off of the coordinates in Hz before the speeds; negative: none");
  cmd->add_flag("--surrogate", args->surrogate,
                 "Also fit polynomial path surrogates around the trial and write their errors (<prefix>_PathSurrogate_fit.csv)");
  cmd->add_flag("--overwrite", args->overwrite, "Replace existing output files");
  c.run = [args] { return runMuscles(*args); };
  return c;
}

}  // namespace myoknee::cli
