// myoknee inspect: what an OpenSim model holds, read and compiled as the other subcommands
// would, printed for people and optionally written as JSON.
#include "commands.h"

#include "myoknee/version.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/osim.h"
#include "myoknee/model/model.h"
#include "myoknee/model/summary.h"
#include "myoknee/units.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace myoknee::cli {
namespace {

using Json = nlohmann::ordered_json;

struct InspectOptions {
  std::string model;
  std::string markers;
  std::string reserves;
  std::string json;
  bool overwrite = false;
};

/// Range ends this far out mean "no range": OpenSim writes ±99999.9 as its default, and the
/// reader's own default is ±1e9.
constexpr double kNoRange = 99999.0;

/// A coordinate range in the units people read: degrees for rotations, metres for translations,
/// as stored for coupled coordinates (whose unit depends on the joint's functions).
struct DisplayRange {
  std::optional<double> min, max;
  const char* unit;
};

DisplayRange displayRange(const model::CoordinateSummary& c) {
  const bool rotational = c.motionType == model::MotionType::Rotational;
  const double scale = rotational ? kRadToDeg : 1.0;
  DisplayRange r{std::nullopt, std::nullopt,
                 rotational ? "deg" : (c.motionType == model::MotionType::Translational ? "m" : "")};
  if (c.rangeMin > -kNoRange) r.min = c.rangeMin * scale;
  if (c.rangeMax < kNoRange) r.max = c.rangeMax * scale;
  return r;
}

std::string flagsOf(const model::CoordinateSummary& c) {
  std::string f;
  auto add = [&f](bool on, const char* name) {
    if (on) f += (f.empty() ? "" : ",") + std::string(name);
  };
  add(c.locked, "locked");
  add(c.clamped, "clamped");
  add(c.prescribed, "prescribed");
  add(c.coupled, "coupled");
  return f.empty() ? "-" : f;
}

/// "20 CustomJoint, 3 WeldJoint" from a count per type.
std::string byType(const std::map<std::string, int>& counts) {
  std::string s;
  for (const auto& [type, n] : counts) s += (s.empty() ? "" : ", ") + fmt::format("{} {}", n, type);
  return s;
}

std::string versionText(int version) {
  if (version <= 0) return "unknown";
  return fmt::format("{}.{} (OpenSimDocument Version {})", version / 10000, (version / 100) % 100, version);
}

/// Everything the report shows, gathered once for the text and the JSON.
struct Report {
  model::ModelSummary summary;
  double mass = 0;
  std::string markersFile, reservesFile;
  int modelMarkers = 0;  ///< markers of the .osim before --markers replaced them
  std::vector<std::string> readerWarnings, compileWarnings;
};

void printReport(const Report& r, std::ostream& out) {
  const model::ModelSummary& s = r.summary;
  auto line = [&out](const char* label, const std::string& value) { out << fmt::format("{:<16}{}\n", label, value); };

  line("model:", s.name);
  line("file:", s.file);
  line("opensim:", versionText(s.openSimVersion));
  line("mass:", fmt::format("{:.3f} kg", r.mass));
  out << "\n";

  line("bodies:", fmt::format("{} (ground not counted), {} offset frames", s.bodies, s.frames));
  int joints = 0;
  for (const auto& [type, n] : s.jointsByType) joints += n;
  line("joints:", fmt::format("{} ({})", joints, byType(s.jointsByType)));
  line("coordinates:", fmt::format("{} ({}); {} locked, {} clamped, {} prescribed, {} coupled by a constraint",
                                   s.coordinates.size(), byType(s.coordinatesByMotionType), s.locked, s.clamped,
                                   s.prescribed, s.coupled));
  line("knee coords:", fmt::format("{} ({} right, {} left)", s.kneeCoordinates.size(), s.kneeCoordinatesRight,
                                   s.kneeCoordinatesLeft));
  if (!s.kneeCoordinates.empty()) {
    out << fmt::format("    {:<20} {:<18} {:<13} {:>10} {:>10} {:<4} {}\n", "name", "joint", "motion", "min", "max",
                       "unit", "flags");
    for (const auto& c : s.coordinates) {
      if (!model::isKneeCoordinate(c.name)) continue;
      const DisplayRange range = displayRange(c);
      auto num = [](const std::optional<double>& v) { return v ? fmt::format("{:.4g}", *v) : std::string("none"); };
      out << fmt::format("    {:<20} {:<18} {:<13} {:>10} {:>10} {:<4} {}\n", c.name, c.joint,
                         model::motionTypeName(c.motionType), num(range.min), num(range.max),
                         *range.unit ? range.unit : "-", flagsOf(c));
    }
  }
  line("constraints:", fmt::format("{} CoordinateCouplerConstraint ({} disabled)", s.couplers, s.couplersDisabled));
  for (const auto& c : s.couplerNames) out << "    " << c << "\n";
  out << "\n";

  line("muscles:", fmt::format("{} ({}); {} not applying force", s.muscles,
                               s.musclesByType.empty() ? "none" : byType(s.musclesByType), s.musclesDisabled));
  line("ligaments:", fmt::format("{} Blankevoort1991Ligament; {} not applying force", s.ligaments, s.ligamentsDisabled));
  line("contact meshes:", fmt::format("{} Smith2018ContactMesh ({} missing)", s.contactMeshes.size(), s.contactMeshesMissing));
  for (const auto& m : s.contactMeshes) {
    out << fmt::format("    {:<20} on {:<20} {} [{}]\n", m.name, m.frame, m.file, m.found ? "found" : "MISSING");
    if (!m.backFile.empty())
      out << fmt::format("    {:<20}    {:<20} back mesh {} [{}]\n", "", "", m.backFile, m.backFound ? "found" : "MISSING");
  }
  line("contacts:", fmt::format("{} Smith2018ArticularContactForce", s.contacts.size()));
  for (const auto& c : s.contacts)
    out << fmt::format("    {:<20} target {}, casting {} ({}){}\n", c.name, c.targetMesh, c.castingMesh,
                       c.formulation, c.appliesForce ? "" : ", not applying force");
  line("springs:", fmt::format("{} SpringGeneralizedForce", s.springs));
  line("actuators:", fmt::format("{} CoordinateActuator{}", s.actuators,
                                 r.reservesFile.empty() ? "" : " (reserves from " + r.reservesFile + " included)"));
  line("markers:", fmt::format("{}{}", s.markers,
                               r.markersFile.empty() ? ""
                                                     : fmt::format(" (from {}, replacing the model's {})", r.markersFile,
                                                                   r.modelMarkers)));
  line("wrap objects:", fmt::format("{}{}", s.wrapObjects,
                                    s.wrapObjects ? " (" + byType(s.wrapObjectsByType) + ")" : std::string()));
  out << "\n";

  const std::size_t n = r.readerWarnings.size() + r.compileWarnings.size() + s.findings.size();
  line("warnings:", std::to_string(n));
  for (const auto& w : r.readerWarnings) out << "  [reader] " << w << "\n";
  for (const auto& w : s.findings) out << "  [model] " << w << "\n";
  for (const auto& w : r.compileWarnings) out << "  [compile] " << w << "\n";
}

Json toJson(const Report& r) {
  const model::ModelSummary& s = r.summary;
  Json j;
  j["myokneeVersion"] = myoknee::version();
  j["model"] = {{"name", s.name},
                {"file", s.file},
                {"openSimVersion", s.openSimVersion > 0 ? Json(s.openSimVersion) : Json(nullptr)},
                {"mass_kg", r.mass}};
  j["bodies"] = {{"count", s.bodies}, {"offsetFrames", s.frames}};
  int joints = 0;
  for (const auto& [type, n] : s.jointsByType) joints += n;
  j["joints"] = {{"count", joints}, {"byType", s.jointsByType}};

  Json coords = Json::array();
  for (const auto& c : s.coordinates) {
    const DisplayRange range = displayRange(c);
    auto num = [](const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); };
    coords.push_back({{"name", c.name},
                      {"joint", c.joint},
                      {"motionType", model::motionTypeName(c.motionType)},
                      {"range", {num(range.min), num(range.max)}},
                      {"rangeUnit", range.unit},
                      {"locked", c.locked},
                      {"clamped", c.clamped},
                      {"prescribed", c.prescribed},
                      {"coupled", c.coupled},
                      {"knee", model::isKneeCoordinate(c.name)}});
  }
  j["coordinates"] = {{"count", s.coordinates.size()},
                      {"byMotionType", s.coordinatesByMotionType},
                      {"locked", s.locked},
                      {"clamped", s.clamped},
                      {"prescribed", s.prescribed},
                      {"coupled", s.coupled},
                      {"knee", {{"right", s.kneeCoordinatesRight}, {"left", s.kneeCoordinatesLeft}, {"names", s.kneeCoordinates}}},
                      {"list", coords}};
  j["constraints"] = {{"couplers", s.couplers}, {"disabled", s.couplersDisabled}, {"list", s.couplerNames}};
  j["muscles"] = {{"count", s.muscles}, {"byType", s.musclesByType}, {"notApplyingForce", s.musclesDisabled}};
  j["ligaments"] = {{"count", s.ligaments}, {"type", "Blankevoort1991Ligament"}, {"notApplyingForce", s.ligamentsDisabled}};
  Json meshes = Json::array();
  for (const auto& m : s.contactMeshes) {
    Json e = {{"name", m.name}, {"frame", m.frame}, {"file", m.file}, {"found", m.found}};
    if (!m.backFile.empty()) {
      e["backFile"] = m.backFile;
      e["backFound"] = m.backFound;
    }
    meshes.push_back(e);
  }
  j["contactMeshes"] = {{"count", s.contactMeshes.size()}, {"missing", s.contactMeshesMissing}, {"list", meshes}};
  Json contacts = Json::array();
  for (const auto& c : s.contacts)
    contacts.push_back({{"name", c.name},
                        {"targetMesh", c.targetMesh},
                        {"castingMesh", c.castingMesh},
                        {"formulation", c.formulation},
                        {"appliesForce", c.appliesForce}});
  j["contacts"] = {{"count", s.contacts.size()}, {"list", contacts}};
  j["springs"] = s.springs;
  j["actuators"] = {{"count", s.actuators}, {"reservesFile", r.reservesFile.empty() ? Json(nullptr) : Json(r.reservesFile)}};
  j["markers"] = {{"count", s.markers}, {"file", r.markersFile.empty() ? Json(nullptr) : Json(r.markersFile)}};
  j["wrapObjects"] = {{"count", s.wrapObjects}, {"byType", s.wrapObjectsByType}};
  j["warnings"] = {{"reader", r.readerWarnings}, {"model", s.findings}, {"compile", r.compileWarnings}};
  return j;
}

int runInspect(const InspectOptions& o) {
  // Refuse a JSON output that would replace a file before doing any work.
  if (!o.json.empty()) checkOutputPath(o.json, o.overwrite);

  model::ModelSpec spec = io::readOsim(o.model);
  Report r;
  r.modelMarkers = static_cast<int>(spec.markers.size());
  if (!o.markers.empty()) {
    io::readMarkerSet(o.markers, spec);
    r.markersFile = o.markers;
  }
  if (!o.reserves.empty()) {
    io::readActuatorForceSet(o.reserves, spec);
    r.reservesFile = o.reserves;
  }
  const std::unique_ptr<const model::Model> compiled = model::compile(spec, model::CompileOptions::withoutContact());

  r.summary = model::summarize(spec);
  r.mass = compiled->totalMass();
  r.readerWarnings = spec.warnings;
  r.compileWarnings = compiled->warnings();
  printReport(r, std::cout);

  if (!o.json.empty()) {
    io::AtomicFile file(o.json);
    file.stream() << toJson(r).dump(2) << "\n";
    file.commit();
    std::cout << "\nwrote " << o.json << "\n";
  }
  return 0;
}

}  // namespace

Command addInspect(CLI::App& app) {
  auto options = std::make_shared<InspectOptions>();
  Command c;
  c.app = app.add_subcommand("inspect", "Read and compile an OpenSim model and report what it holds");
  c.app->add_option("model", options->model, "The OpenSim model (.osim)")->required();
  c.app->add_option("--markers", options->markers, "A MarkerSet .xml that replaces the model's markers");
  c.app->add_option("--reserves", options->reserves, "A ForceSet .xml of reserve CoordinateActuators to add");
  c.app->add_option("--json", options->json, "Also write the report as JSON to this file");
  c.app->add_flag("--overwrite", options->overwrite, "Replace the --json file if it exists");
  c.run = [options] { return runInspect(*options); };
  return c;
}

}  // namespace myoknee::cli
