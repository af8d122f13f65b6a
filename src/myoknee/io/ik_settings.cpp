// Reading OpenSim IK setup and task set files.
#include "myoknee/io/ik_settings.h"

#include "myoknee/error.h"
#include "myoknee/io/osim_xml.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace myoknee::io {
namespace {

using detail::XmlFile;

/// A file property: "" when absent, empty or OpenSim's "Unassigned".
std::string fileProperty(pugi::xml_node node, const char* name) {
  std::string s = detail::childText(node, name);
  return s == "Unassigned" ? std::string() : s;
}

/// A file name resolved relative to `dir` (absolute names and "" unchanged).
std::string resolve(const std::filesystem::path& dir, const std::string& file) {
  if (file.empty()) return file;
  std::filesystem::path p(file);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (dir / p).lexically_normal().string();
}

/// First element named `name` at or below `node` (depth-first, document order).
pugi::xml_node findDescendant(pugi::xml_node node, const char* name) {
  if (std::string(node.name()) == name) return node;
  return node.find_node([name](pugi::xml_node n) { return std::string(n.name()) == name; });
}

/// Child `name` as a number that must be finite and ≥ 0 (a task weight).
double weightOf(const XmlFile& f, pugi::xml_node task) {
  pugi::xml_node w = task.child("weight");
  if (!w) return 1.0;
  const std::vector<double> v = detail::numbers(f, w);
  if (v.size() != 1 || !std::isfinite(v[0]) || v[0] < 0)
    detail::fail(f, w, "expected one finite non-negative weight, found '" + detail::text(w) + "'");
  return v[0];
}

IKTaskSet parseTaskSet(const XmlFile& f, pugi::xml_node set);

/// The tasks of an <IKTaskSet> element, inline or in the file its `file` attribute names.
IKTaskSet readTaskSetElement(const XmlFile& f, pugi::xml_node set) {
  const std::string ref = set.attribute("file").as_string();
  if (ref.empty() || ref == "Unassigned") return parseTaskSet(f, set);
  const std::string path = resolve(std::filesystem::path(f.path).parent_path(), ref);
  return readIKTaskSet(path);
}

IKTaskSet parseTaskSet(const XmlFile& f, pugi::xml_node set) {
  IKTaskSet tasks;
  pugi::xml_node objects = set.child("objects");
  if (!objects) objects = set;
  for (pugi::xml_node t : objects.children()) {
    const std::string type = t.name();
    if (type != "IKMarkerTask" && type != "IKCoordinateTask") {
      if (t.type() == pugi::node_element)
        detail::fail(f, t, "expected IKMarkerTask or IKCoordinateTask, found <" + type + ">");
      continue;
    }
    const std::string name = detail::nameOf(t);
    if (name.empty()) detail::fail(f, t, "a task needs a name attribute (the marker or coordinate name)");
    const bool apply = detail::childBool(f, t, "apply", true);
    const double weight = weightOf(f, t);
    if (type == "IKMarkerTask") {
      tasks.markers.push_back({name, apply, weight});
      continue;
    }
    IKCoordinateTask c;
    c.name = name;
    c.apply = apply;
    c.weight = weight;
    c.source = f.path;
    c.where = detail::where(f, t);
    const std::string vt = detail::childText(t, "value_type");
    if (vt.empty() || vt == "default_value") c.valueType = IKCoordinateTask::ValueType::DefaultValue;
    else if (vt == "manual_value") c.valueType = IKCoordinateTask::ValueType::ManualValue;
    else if (vt == "from_file") c.valueType = IKCoordinateTask::ValueType::FromFile;
    else detail::fail(f, t.child("value_type"), "expected value_type default_value, manual_value or from_file, found '" + vt + "'");
    c.value = detail::childNumber(f, t, "value", 0.0);
    if (!std::isfinite(c.value)) detail::fail(f, t.child("value"), "expected a finite value");
    tasks.coordinates.push_back(c);
  }
  return tasks;
}

}  // namespace

IKTaskSet readIKTaskSet(const std::string& path) {
  XmlFile f;
  detail::loadXml(path, f);
  pugi::xml_node set = findDescendant(f.doc.document_element(), "IKTaskSet");
  if (!set) throw InputError(inputMessage(path, "", "no <IKTaskSet> element"));
  return readTaskSetElement(f, set);
}

IKSettings readIKSettings(const std::string& path) {
  XmlFile f;
  detail::loadXml(path, f);
  pugi::xml_node root = f.doc.document_element();
  pugi::xml_node tool;
  for (const char* name : {"InverseKinematicsTool", "COMAKInverseKinematicsTool"})
    if ((tool = findDescendant(root, name))) break;
  if (!tool)
    throw InputError(inputMessage(path, detail::xmlPath(root), "expected an <InverseKinematicsTool> or <COMAKInverseKinematicsTool> element"));

  IKSettings s;
  s.file = path;
  s.tool = tool.name();
  s.name = detail::nameOf(tool);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  s.modelFile = fileProperty(tool, "model_file");
  s.markerFile = fileProperty(tool, "marker_file");
  s.coordinateFile = fileProperty(tool, "coordinate_file");
  s.outputMotionFile = fileProperty(tool, "output_motion_file");
  s.resultsDirectory = fileProperty(tool, "results_directory");
  s.modelPath = resolve(dir, s.modelFile);
  s.markerPath = resolve(dir, s.markerFile);
  s.coordinatePath = resolve(dir, s.coordinateFile);
  s.resultsDirectoryPath = resolve(dir, s.resultsDirectory);
  const bool comak = s.tool == "COMAKInverseKinematicsTool";
  s.outputMotionPath = resolve(comak && !s.resultsDirectory.empty() ? std::filesystem::path(s.resultsDirectoryPath) : dir,
                               s.outputMotionFile);

  if (pugi::xml_node tr = tool.child("time_range")) {
    const std::vector<double> v = detail::numbers(f, tr);
    if (v.size() != 2 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || v[1] < v[0])
      detail::fail(f, tr, "expected two finite times, start ≤ end, found '" + detail::text(tr) + "'");
    s.timeRange = std::array<double, 2>{v[0], v[1]};
  }
  // InverseKinematicsTool names them accuracy / constraint_weight; COMAK prefixes ik_.
  for (const char* name : {"accuracy", "ik_accuracy"})
    if (pugi::xml_node a = tool.child(name)) {
      s.accuracy = detail::childNumber(f, tool, name, s.accuracy);
      if (!(s.accuracy > 0) || !std::isfinite(s.accuracy)) detail::fail(f, a, "expected a positive accuracy");
    }
  for (const char* name : {"constraint_weight", "ik_constraint_weight"})
    if (pugi::xml_node w = tool.child(name)) {
      s.constraintWeight = detail::childNumber(f, tool, name, s.constraintWeight);
      if (!(s.constraintWeight > 0)) detail::fail(f, w, "expected a positive constraint weight (or Inf)");
    }
  s.reportErrors = detail::childBool(f, tool, "report_errors", true);

  if (pugi::xml_node set = findDescendant(tool, "IKTaskSet")) s.tasks = readTaskSetElement(f, set);

  if (comak) {
    for (const auto& p : detail::childWords(tool, "secondary_coordinates")) s.secondaryCoordinates.push_back(detail::lastPathComponent(p));
    s.secondaryCoupledCoordinate = detail::lastPathComponent(detail::childText(tool, "secondary_coupled_coordinate"));
    s.secondaryConstraintFunctionFile = fileProperty(tool, "secondary_constraint_function_file");
    s.secondaryConstraintFunctionPath = resolve(dir, s.secondaryConstraintFunctionFile);
  }
  return s;
}

void addSecondaryCouplers(const std::string& functionFile, const std::string& independentCoordinate, model::ModelSpec& spec) {
  XmlFile f;
  detail::loadXml(functionFile, f);
  pugi::xml_node set = findDescendant(f.doc.document_element(), "FunctionSet");
  if (!set) throw InputError(inputMessage(functionFile, "", "no <FunctionSet> element"));
  pugi::xml_node objects = set.child("objects");
  if (!objects) objects = set;
  auto hasCoordinate = [&](const std::string& n) {
    return std::any_of(spec.coordinates.begin(), spec.coordinates.end(), [&](const model::CoordinateSpec& c) { return c.name == n; });
  };
  if (!hasCoordinate(independentCoordinate))
    throw InputError(inputMessage(functionFile, "", fmt::format("independent coordinate '{}' is not in model '{}'", independentCoordinate, spec.name)));
  for (pugi::xml_node fn : objects.children()) {
    if (fn.type() != pugi::node_element) continue;
    const std::string dependent = detail::lastPathComponent(detail::nameOf(fn));
    if (!hasCoordinate(dependent))
      detail::fail(f, fn, fmt::format("function names coordinate '{}', which is not in model '{}'", dependent, spec.name));
    model::CouplerConstraintSpec c;
    c.name = dependent + "_function";
    c.independentCoordinates = {independentCoordinate};
    c.dependentCoordinate = dependent;
    c.function = detail::parseFunction(f, fn);
    spec.couplers.push_back(std::move(c));
  }
}

}  // namespace myoknee::io
