#include "myoknee/io/study_file.h"

#include "myoknee/io/c3d_export.h"

#include "myoknee/error.h"
#include "myoknee/io/comak_settings.h"
#include "myoknee/io/osim_xml.h"
#include "myoknee/io/path_names.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>

namespace myoknee::io {

namespace fs = std::filesystem;

namespace {

using detail::fail;
using detail::XmlFile;

constexpr const char* kSameFolder = "a second name that differs from an earlier one only in case (the two would share a result folder on macOS and Windows)";

struct Reader {
  XmlFile f;
  fs::path root, folder;

  /// Checks that every attribute of `e` is one of `allowed`.
  void only(pugi::xml_node e, std::initializer_list<const char*> allowed) {
    for (auto a : e.attributes()) {
      bool ok = false;
      for (const char* n : allowed) ok = ok || std::string(a.name()) == n;
      if (!ok) {
        std::string list;
        for (const char* n : allowed) list += std::string(list.empty() ? "" : ", ") + n;
        fail(f, e, fmt::format("unknown attribute '{}' (expected one of: {})", a.name(), list));
      }
    }
  }
  std::string required(pugi::xml_node e, const char* name) {
    const std::string v = e.attribute(name).as_string();
    if (v.empty()) fail(f, e, fmt::format("needs a non-empty '{}' attribute", name));
    return v;
  }
  std::string file(pugi::xml_node e, const char* name, bool mustHave) {
    const std::string v = e.attribute(name).as_string();
    if (v.empty()) {
      if (mustHave) fail(f, e, fmt::format("needs a non-empty '{}' attribute (a file)", name));
      return "";
    }
    const bool local = v.rfind("./", 0) == 0 || v.rfind("../", 0) == 0;
    const fs::path p = fs::path(v).is_absolute() ? fs::path(v) : (local ? folder : root) / v;
    const std::string s = p.lexically_normal().string();
    if (!fs::exists(s)) fail(f, e, fmt::format("{}=\"{}\": file {} does not exist", name, v, s));
    return s;
  }
  double number(pugi::xml_node e, const char* name, double fallback) {
    const auto a = e.attribute(name);
    if (!a) return fallback;
    double v = 0;
    if (!detail::parseScalar(a.as_string(), v) || !std::isfinite(v)) fail(f, e, fmt::format("{}=\"{}\": expected a number", name, a.as_string()));
    return v;
  }
  bool flag(pugi::xml_node e, const char* name, bool fallback) {
    const auto a = e.attribute(name);
    if (!a) return fallback;
    const std::string v = a.as_string();
    if (v == "true") return true;
    if (v == "false") return false;
    fail(f, e, fmt::format("{}=\"{}\": expected true or false", name, v));
  }
  static std::vector<std::string> words(pugi::xml_node e, const char* name) {
    std::istringstream in(e.attribute(name).as_string());
    std::vector<std::string> out;
    for (std::string w; in >> w;) out.push_back(w);
    return out;
  }
};

VariantSpec readVariant(Reader& r, pugi::xml_node e) {
  r.only(e, {"name", "solver", "model", "lowpass", "volume_weighted", "convention", "coordinates", "secondary_coordinates",
             "secondary_driver", "emg_weight", "electromechanical_delay", "max_iterations", "step", "activation_dynamics", "c1", "c2", "shape_factor",
             "calibrated", "muscle_force", "passive_muscle_force", "comak_settings", "warm_start", "mode", "alpha", "beta", "gamma",
             "contact_energy_weight", "reserve_weight", "udot_tolerance", "settle", "line_search", "muscle_model", "side"});
  VariantSpec v;
  v.name = r.required(e, "name");
  if (const auto m = pathNameMessage(v.name, "variant name"); !m.empty()) fail(r.f, e, m);
  const std::string solver = r.required(e, "solver");
  if (solver == "static_optimization") v.solver = Solver::StaticOptimization;
  else if (solver == "emg_assisted") v.solver = Solver::EmgAssisted;
  else if (solver == "comak") v.solver = Solver::Comak;
  else fail(r.f, e, fmt::format("solver=\"{}\": expected static_optimization, emg_assisted or comak", solver));
  for (auto a : e.attributes()) v.settings[a.name()] = a.as_string();
  v.model = e.attribute("model").as_string();
  v.lowpass = r.number(e, "lowpass", v.lowpass);
  if (v.lowpass == 0) fail(r.f, e, "lowpass=\"0\": expected a cut-off > 0 Hz, or a negative one for none");
  v.volumeWeighted = r.flag(e, "volume_weighted", v.solver == Solver::Comak);
  v.convention = e.attribute("convention") ? e.attribute("convention").as_string() : v.convention;
  if (v.convention != "opensim33" && v.convention != "tendon") fail(r.f, e, "convention: expected opensim33 or tendon");
  if (e.attribute("muscle_model")) v.muscleModel = e.attribute("muscle_model").as_string();
  if (v.muscleModel != "default" && v.muscleModel != "seed")
    fail(r.f, e, fmt::format("muscle_model=\"{}\": expected default or seed", v.muscleModel));
  const bool seed = v.muscleModel == "seed";
  if (seed && v.solver == Solver::StaticOptimization) {
    if (e.attribute("convention") && v.convention != "tendon")
      fail(r.f, e, "convention=\"opensim33\" does not go with muscle_model=\"seed\" (its force is the tendon's, a·Fmax·fL·fV·cos α)");
    v.convention = "tendon";
  }
  v.coordinates = Reader::words(e, "coordinates");
  v.secondaryCoordinates = Reader::words(e, "secondary_coordinates");
  v.secondaryDriver = e.attribute("secondary_driver").as_string();
  if (v.solver != Solver::Comak && v.secondaryCoordinates.empty() != v.secondaryDriver.empty())
    fail(r.f, e, "secondary_coordinates and secondary_driver go together");
  if (v.solver == Solver::Comak && e.attribute("secondary_driver"))
    fail(r.f, e, "secondary_driver is a setting of solver=\"emg_assisted\" (COMAK solves its secondary_coordinates)");
  // Solver settings of one solver each (study/variant_solvers.h maps them).
  const std::pair<const char*, Solver> only[] = {
      {"warm_start", Solver::StaticOptimization}, {"mode", Solver::EmgAssisted},
      {"alpha", Solver::EmgAssisted},             {"beta", Solver::EmgAssisted},
      {"gamma", Solver::EmgAssisted},             {"contact_energy_weight", Solver::Comak},
      {"reserve_weight", Solver::Comak},          {"udot_tolerance", Solver::Comak},
      {"settle", Solver::Comak},                  {"line_search", Solver::Comak},
      {"side", Solver::Comak}};
  for (const auto& [name, solver] : only)
    if (e.attribute(name) && v.solver != solver) fail(r.f, e, fmt::format("{} is a setting of solver=\"{}\"", name, toString(solver)));
  v.warmStart = r.flag(e, "warm_start", v.warmStart);
  v.mode = e.attribute("mode") ? e.attribute("mode").as_string() : v.mode;
  if (v.mode != "assisted" && v.mode != "hybrid") fail(r.f, e, fmt::format("mode=\"{}\": expected assisted or hybrid", v.mode));
  if (v.mode == "hybrid" && e.attribute("gamma"))
    fail(r.f, e, "gamma weighs the EMG tracking of mode=\"assisted\"; hybrid mode fixes the EMG muscles and has no such term");
  v.alpha = r.number(e, "alpha", v.alpha);
  v.beta = r.number(e, "beta", v.beta);
  v.gamma = r.number(e, "gamma", v.gamma);
  if (v.alpha < 0 || v.beta < 0 || v.gamma < 0) fail(r.f, e, "alpha, beta, gamma: expected weights ≥ 0");
  for (const auto& [name, field] : {std::pair{"contact_energy_weight", &v.contactEnergyWeight}, {"reserve_weight", &v.reserveWeight},
                                    {"udot_tolerance", &v.udotTolerance}})
    if (e.attribute(name)) {
      *field = r.number(e, name, 0);
      if (**field < 0 || (**field == 0 && std::string(name) == "udot_tolerance"))
        fail(r.f, e, fmt::format("{}: expected a {}", name, std::string(name) == "udot_tolerance" ? "tolerance > 0" : "weight ≥ 0"));
    }
  if (e.attribute("settle")) v.settle = r.flag(e, "settle", true);
  if (e.attribute("side")) {
    v.side = e.attribute("side").value();
    if (v.side != "left" && v.side != "right" && v.side != "l" && v.side != "r") fail(r.f, e, "side: expected left or right");
  }
  if (e.attribute("line_search")) v.lineSearch = r.flag(e, "line_search", true);
  // A COMAKTool settings file: read now, so that a bad one stops the study before it runs (what
  // the solver makes of it is checked by checkStudySettings, also before any run).
  if (e.attribute("comak_settings")) {
    if (v.solver != Solver::Comak) fail(r.f, e, "comak_settings is a setting of solver=\"comak\"");
    v.comakSettings = r.file(e, "comak_settings", true);
    try {
      v.comakTool = std::make_shared<ComakToolSettings>(readComakSettings(v.comakSettings));
    } catch (const InputError& x) {
      fail(r.f, e, fmt::format("comak_settings=\"{}\": {}", e.attribute("comak_settings").as_string(), x.what()));
    }
  }
  const bool toolEmg = v.comakTool && v.comakTool->isEmgAssisted, toolDynamics = v.comakTool && v.comakTool->useActivationDynamics;
  v.emgWeight = r.number(e, "emg_weight", toolEmg ? 1 : 0);
  if (v.emgWeight < 0) fail(r.f, e, "emg_weight: expected a weight ≥ 0");
  v.electromechanicalDelay = r.number(e, "electromechanical_delay", v.electromechanicalDelay);
  if (e.attribute("max_iterations")) {
    if (v.solver == Solver::StaticOptimization) fail(r.f, e, "max_iterations is a setting of solver=\"emg_assisted\" or \"comak\"");
    const double n = r.number(e, "max_iterations", 0);
    if (!(n >= 1 && n <= 1e6 && std::floor(n) == n)) fail(r.f, e, "max_iterations: expected a whole number from 1 to 1000000");
    v.maxIterations = static_cast<int>(n);
  }
  v.comakStep = r.number(e, "step", 0);
  if (v.comakStep < 0) fail(r.f, e, "step: expected a time step ≥ 0 s");
  if (v.solver != Solver::Comak && (e.attribute("emg_weight") || e.attribute("step") ||
                                           e.attribute("muscle_force") || e.attribute("passive_muscle_force")))
    fail(r.f, e, "emg_weight, step, muscle_force and passive_muscle_force are settings of solver=\"comak\"");
  if (v.solver == Solver::StaticOptimization && e.attribute("activation_dynamics"))
    fail(r.f, e, "activation_dynamics is a setting of solver=\"emg_assisted\" or \"comak\" (static optimisation has none)");
  if (seed && (e.attribute("muscle_force") || e.attribute("passive_muscle_force")))
    fail(r.f, e, "muscle_model=\"seed\" sets the muscle force (rigid tendon, no passive force): muscle_force and passive_muscle_force do not go with it");
  if (e.attribute("muscle_force")) v.muscleForce = e.attribute("muscle_force").as_string();
  if (seed && v.solver == Solver::Comak) v.muscleForce = "rigid_tendon";
  if (v.muscleForce != "max_isometric" && v.muscleForce != "rigid_tendon")
    fail(r.f, e, fmt::format("muscle_force=\"{}\": expected max_isometric or rigid_tendon", v.muscleForce));
  v.passiveMuscleForce = r.flag(e, "passive_muscle_force", false);
  const bool rigidTendon = e.attribute("muscle_force") ? v.muscleForce == "rigid_tendon" : v.comakTool && v.comakTool->useMusclePhysiology;
  if (v.passiveMuscleForce && !rigidTendon)
    fail(r.f, e, "passive_muscle_force needs muscle_force=\"rigid_tendon\" (or use_muscle_physiology in comak_settings)");
  v.activationDynamics = r.flag(e, "activation_dynamics", defaultActivationDynamics(v.solver, v.muscleModel, toolDynamics));
  if (!v.activationDynamics && (e.attribute("c1") || e.attribute("c2") || e.attribute("shape_factor")))
    fail(r.f, e, "c1, c2 and shape_factor are settings of activation_dynamics=\"true\"");
  v.c1 = r.number(e, "c1", v.c1);
  v.c2 = r.number(e, "c2", v.c2);
  v.shapeFactor = r.number(e, "shape_factor", v.shapeFactor);
  if (!(v.c1 > -1 && v.c1 < 1) || !(v.c2 > -1 && v.c2 < 1)) fail(r.f, e, "c1, c2: expected -1 < c1, c2 < 1");
  v.calibrated = r.flag(e, "calibrated", false);
  if (v.calibrated && v.solver == Solver::StaticOptimization)
    fail(r.f, e, "calibrated is a setting of solver=\"emg_assisted\" or \"comak\"");
  if (v.calibrated && v.comakTool)
    fail(r.f, e, "comak_settings does not go with calibrated=\"true\" (the calibration loop takes its coordinates from the variant's attributes)");
  return v;
}

/// window_index | window_at, and (plates) window_threshold, window_min_duration: each only with a window.
void readWindowChoice(Reader& r, pugi::xml_node e, bool c3dEvents, TrialSpec& t) {
  for (const char* a : {"window_index", "window_at", "window_threshold", "window_min_duration"})
    if (e.attribute(a) && t.window.empty()) fail(r.f, e, fmt::format("{} goes with window=\"stance\" or \"cycle\"", a));
  if (e.attribute("window_index") && e.attribute("window_at")) fail(r.f, e, "window_index and window_at exclude each other");
  const double index = r.number(e, "window_index", 1);
  if (!(index >= 1 && index <= 1e6 && std::floor(index) == index))
    fail(r.f, e, fmt::format("window_index=\"{}\": expected a whole number ≥ 1 (the first window within the coordinates is 1)",
                             e.attribute("window_index").as_string()));
  t.windowIndex = static_cast<int>(index);
  t.windowAt = r.number(e, "window_at", t.windowAt);
  for (const char* a : {"window_threshold", "window_min_duration"})
    if (e.attribute(a) && c3dEvents) fail(r.f, e, fmt::format("{} is a setting of a window from the force plates (the .c3d gives its events)", a));
  t.windowThreshold = r.number(e, "window_threshold", t.windowThreshold);
  t.windowMinDuration = r.number(e, "window_min_duration", t.windowMinDuration);
  if (!(t.windowMinDuration >= 0))
    fail(r.f, e, fmt::format("window_min_duration=\"{}\": expected a duration ≥ 0 s", e.attribute("window_min_duration").as_string()));
}

TrialSpec readTrial(Reader& r, pugi::xml_node e) {
  r.only(e, {"name", "coordinates", "external_loads", "grf", "emg", "c3d_frame_at_zero", "start", "end", "window", "window_index", "window_at",
             "window_threshold", "window_min_duration", "c3d", "rotate", "ik_tasks", "plate_feet", "left_foot_body", "right_foot_body"});
  TrialSpec t;
  t.name = r.required(e, "name");
  if (const auto m = pathNameMessage(t.name, "trial name"); !m.empty()) fail(r.f, e, m);
  t.c3d = r.file(e, "c3d", false);
  if (!t.c3d.empty()) {
    for (const char* a : {"coordinates", "external_loads", "grf", "emg", "c3d_frame_at_zero"})
      if (e.attribute(a)) fail(r.f, e, fmt::format("c3d holds the whole trial: {} does not go with it", a));
    t.c3dRotation = e.attribute("rotate") ? e.attribute("rotate").as_string() : t.c3dRotation;
    try {
      (void)parseAxisRotation(t.c3dRotation);
    } catch (const InputError& x) {
      fail(r.f, e, std::string("rotate: ") + x.what());
    }
    t.ikTasks = r.file(e, "ik_tasks", false);
    for (const auto& w : Reader::words(e, "plate_feet")) {
      try {
        t.plateFeet.push_back(parsePlateFoot(w, "plate_feet"));
      } catch (const InputError& x) {
        fail(r.f, e, x.what());
      }
    }
  } else {
    for (const char* a : {"rotate", "ik_tasks", "plate_feet"})
      if (e.attribute(a)) fail(r.f, e, fmt::format("{} is a setting of a c3d trial", a));
  }
  if (e.attribute("left_foot_body")) t.leftFootBody = r.required(e, "left_foot_body");
  if (e.attribute("right_foot_body")) t.rightFootBody = r.required(e, "right_foot_body");
  t.coordinates = r.file(e, "coordinates", t.c3d.empty());
  t.externalLoads = r.file(e, "external_loads", false);
  t.grf = r.file(e, "grf", false);
  if (!t.grf.empty() && t.externalLoads.empty()) fail(r.f, e, "grf needs external_loads (the ExternalLoads .xml it is the data of)");
  t.emg = r.file(e, "emg", false);
  const bool c3d = fs::path(t.emg).extension() == ".c3d" || !t.c3d.empty();
  const double frameAtZero = r.number(e, "c3d_frame_at_zero", -1);
  if (!(frameAtZero >= -1 && frameAtZero <= 1e9 && std::floor(frameAtZero) == frameAtZero))
    fail(r.f, e, fmt::format("c3d_frame_at_zero=\"{}\": expected a whole number of frames", frameAtZero));
  t.c3dFrameAtZero = static_cast<int>(frameAtZero);
  if (c3d && t.c3d.empty() && t.c3dFrameAtZero < 0) fail(r.f, e, "a .c3d emg needs c3d_frame_at_zero (the c3d frame at t = 0 of the coordinates)");
  if (!c3d && e.attribute("c3d_frame_at_zero")) fail(r.f, e, "c3d_frame_at_zero applies to a .c3d emg only");
  t.start = r.number(e, "start", t.start);
  t.end = r.number(e, "end", t.end);
  if (t.start >= t.end) fail(r.f, e, "start must be before end");
  t.window = e.attribute("window").as_string();
  if (!t.window.empty() && t.window != "stance" && t.window != "cycle")
    fail(r.f, e, fmt::format("window=\"{}\": expected stance or cycle (from the .c3d's gait events or the force plates)", t.window));
  if (!t.window.empty() && !c3d && t.externalLoads.empty())
    fail(r.f, e, "window takes the gait events of a .c3d (c3d, or a .c3d emg) or the force plates of external_loads");
  if (!t.window.empty() && (e.attribute("start") || e.attribute("end"))) fail(r.f, e, "window and start/end exclude each other");
  readWindowChoice(r, e, c3d, t);
  for (auto c : e.children()) {
    if (c.type() != pugi::node_element) continue;
    if (std::string(c.name()) != "ContactReference") fail(r.f, c, fmt::format("unknown element <{}> (expected <ContactReference>)", c.name()));
    if (t.hasContactReference) fail(r.f, c, "a trial has at most one <ContactReference>");
    r.only(c, {"file", "alignment", "total", "medial", "lateral"});
    t.hasContactReference = true;
    t.contactReference.file = r.file(c, "file", true);
    if (c.attribute("alignment")) t.contactReference.alignment = c.attribute("alignment").as_string();
    if (t.contactReference.alignment != "percent" && t.contactReference.alignment != "time")
      fail(r.f, c, "alignment: expected percent or time");
    if (c.attribute("total")) t.contactReference.total = c.attribute("total").as_string();
    if (c.attribute("medial")) t.contactReference.medial = c.attribute("medial").as_string();
    if (c.attribute("lateral")) t.contactReference.lateral = c.attribute("lateral").as_string();
  }
  return t;
}

}  // namespace

StudySpec readStudyFile(const std::string& path, const std::string& rootOverride) {
  Reader r;
  detail::loadXml(path, r.f);
  const pugi::xml_node s = r.f.doc.child("Study");
  if (!s) throw InputError(inputMessage(path, "", "a <Study> root element"));
  r.only(s, {"name", "root"});
  r.folder = fs::absolute(fs::path(path)).parent_path();
  r.root = rootOverride.empty() ? r.folder / s.attribute("root").as_string() : fs::absolute(rootOverride);
  r.root = r.root.lexically_normal();
  if (!fs::is_directory(r.root)) fail(r.f, s, fmt::format("root folder {} does not exist", r.root.string()));
  StudySpec out;
  out.name = s.attribute("name").as_string();
  out.source = path;
  out.root = r.root.string();
  std::set<std::string> variantNames, subjectNames, variantFolders, subjectFolders;
  for (auto v : s.children("Variant")) {
    out.variants.push_back(readVariant(r, v));
    if (!variantNames.insert(out.variants.back().name).second) fail(r.f, v, "a second variant of this name");
    if (!variantFolders.insert(folderKey(out.variants.back().name)).second) fail(r.f, v, kSameFolder);
  }
  for (auto e : s.children()) {
    if (e.type() != pugi::node_element) continue;
    const std::string n = e.name();
    if (n == "Variant") continue;
    if (n != "Subject") fail(r.f, e, fmt::format("unknown element <{}> (expected <Variant> or <Subject>)", n));
    r.only(e, {"name", "model", "reserves", "emg_map", "body_weight", "knee_joint", "moment_coordinates", "variants",
               "calibration_trials", "calibration_dofs", "calibration_evaluations", "calibration_contact_weights",
               "calibration_iterations", "calibration_tolerance", "calibration_proximal_weight", "calibration_contact_model",
               "tibiofemoral_contact"});
    SubjectSpec sub;
    sub.name = r.required(e, "name");
    if (const auto m = pathNameMessage(sub.name, "subject name"); !m.empty()) fail(r.f, e, m);
    if (!subjectNames.insert(sub.name).second) fail(r.f, e, "a second subject of this name");
    if (!subjectFolders.insert(folderKey(sub.name)).second) fail(r.f, e, kSameFolder);
    sub.model = r.file(e, "model", true);
    sub.reserves = r.file(e, "reserves", false);
    sub.emgMap = r.file(e, "emg_map", false);
    sub.bodyWeight = r.number(e, "body_weight", 0);
    if (!(sub.bodyWeight > 0)) fail(r.f, e, "needs body_weight, a positive force in N");
    sub.kneeJoint = r.required(e, "knee_joint");
    sub.momentCoordinates = Reader::words(e, "moment_coordinates");
    sub.tibiofemoralContact = Reader::words(e, "tibiofemoral_contact");
    if (sub.tibiofemoralContact.size() > 2) fail(r.f, e, "tibiofemoral_contact: one contact force, or two (medial lateral)");
    sub.variants = Reader::words(e, "variants");
    sub.calibrationTrials = Reader::words(e, "calibration_trials");
    sub.calibrationDofs = Reader::words(e, "calibration_dofs");
    sub.calibrationEvaluations = static_cast<long>(r.number(e, "calibration_evaluations", 0));
    if (sub.calibrationEvaluations < 0) fail(r.f, e, "calibration_evaluations: expected a count ≥ 0 (0: CEINMS's budget)");
    const double iterations = r.number(e, "calibration_iterations", sub.calibrationIterations);
    if (!(iterations >= 1 && iterations <= 100 && std::floor(iterations) == iterations))
      fail(r.f, e, "calibration_iterations: expected a whole number from 1 to 100");
    sub.calibrationIterations = static_cast<int>(iterations);
    sub.calibrationTolerance = r.number(e, "calibration_tolerance", sub.calibrationTolerance);
    if (!(sub.calibrationTolerance > 0)) fail(r.f, e, "calibration_tolerance: expected a relative change > 0, e.g. 0.05");
    sub.calibrationProximalWeight = r.number(e, "calibration_proximal_weight", sub.calibrationProximalWeight);
    if (!(sub.calibrationProximalWeight >= 0 && std::isfinite(sub.calibrationProximalWeight)))
      fail(r.f, e, "calibration_proximal_weight: expected a fraction of the objective ≥ 0, e.g. 0.01");
    if (e.attribute("calibration_contact_weights")) {
      const auto w = Reader::words(e, "calibration_contact_weights");
      char* end = nullptr;
      std::vector<double> v;
      for (const auto& x : w) {
        v.push_back(std::strtod(x.c_str(), &end));
        if (*end != '\0' || !(v.back() >= 0) || !std::isfinite(v.back())) v.clear();
      }
      if (w.size() != 2 || v.size() != 2)
        fail(r.f, e, "calibration_contact_weights: expected two weights ≥ 0 in 1/N (medial lateral), e.g. \"0.001 0.001\"");
      sub.calibrationMedialWeight = v[0];
      sub.calibrationLateralWeight = v[1];
    }
    if (sub.variants.empty())
      for (const auto& v : out.variants) sub.variants.push_back(v.name);
    std::set<std::string> trialNames, trialFolders;
    for (auto c : e.children()) {
      if (c.type() != pugi::node_element) continue;
      const std::string cn = c.name();
      if (cn == "Model") {
        r.only(c, {"name", "file", "reserves"});
        const std::string mn = r.required(c, "name");
        if (!sub.models.emplace(mn, r.file(c, "file", true)).second) fail(r.f, c, "a second model of this name");
        if (c.attribute("reserves")) sub.modelReserves[mn] = r.file(c, "reserves", true);
      } else if (cn == "Trial") {
        sub.trials.push_back(readTrial(r, c));
        if (!trialNames.insert(sub.trials.back().name).second) fail(r.f, c, "a second trial of this name");
        if (!trialFolders.insert(folderKey(sub.trials.back().name)).second) fail(r.f, c, kSameFolder);
        if (sub.trials.back().emg.empty() == false && sub.emgMap.empty()) fail(r.f, c, "EMG needs the subject's emg_map");
      } else {
        fail(r.f, c, fmt::format("unknown element <{}> (expected <Model> or <Trial>)", cn));
      }
    }
    sub.calibrationContactModel = e.attribute("calibration_contact_model").as_string();
    if (!sub.calibrationContactModel.empty() && !sub.models.count(sub.calibrationContactModel))
      fail(r.f, e, "calibration_contact_model: expected the name of one of the subject's <Model>s (got '" + sub.calibrationContactModel + "')");
    for (const auto& v : sub.variants) {
      if (!variantNames.count(v)) fail(r.f, e, fmt::format("variants: no <Variant name=\"{}\">", v));
      const auto& spec = out.variant(v);
      if (!spec.model.empty() && !sub.models.count(spec.model))
        fail(r.f, e, fmt::format("variant {} runs on model '{}', which this subject has no <Model> of", v, spec.model));
      if (spec.usesEmg())
        for (const auto& t : sub.trials)
          if (t.emg.empty()) fail(r.f, e, fmt::format("variant {} needs EMG, which trial {} has none of", v, t.name));
      if (spec.comakTool && sub.reserves.empty() && !spec.comakTool->forceSetPath.empty() && !spec.comakTool->replaceForceSet &&
          !fs::exists(spec.comakTool->forceSetPath))
        fail(r.f, e, fmt::format("variant {}: the subject gives no reserves and the force_set_file of {}, {}, does not exist", v,
                                 spec.comakSettings, spec.comakTool->forceSetPath));
      if (spec.calibrated && sub.calibrationTrials.empty())
        fail(r.f, e, fmt::format("variant {} is calibrated: the subject needs calibration_trials", v));
      if (spec.calibrated && sub.calibrationDofs.empty() && sub.momentCoordinates.empty())
        fail(r.f, e, fmt::format("variant {} is calibrated: the subject needs calibration_dofs or moment_coordinates", v));
    }
    for (const auto& ct : sub.calibrationTrials)
      if (!trialNames.count(ct)) fail(r.f, e, fmt::format("calibration_trials: no <Trial name=\"{}\"> in this subject", ct));
    out.subjects.push_back(std::move(sub));
  }
  if (out.subjects.empty()) fail(r.f, s, "no <Subject>");
  return out;
}

}  // namespace myoknee::io
