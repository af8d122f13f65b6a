// Reading OpenSim IK setup and task set files.
#include "myoknee/io/ik_settings.h"

#include "myoknee/error.h"
#include "myoknee/io/function_set.h"
#include "myoknee/io/osim_xml.h"
#include "myoknee/io/tool_settings_xml.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace myoknee::io {
namespace {

using detail::XmlFile;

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

IKTaskSet detail::readIKTaskSetElement(const XmlFile& f, pugi::xml_node set) {
  const std::string ref = set.attribute("file").as_string();
  if (ref.empty() || ref == "Unassigned") return parseTaskSet(f, set);
  const std::string path = detail::resolvePath(std::filesystem::path(f.path).parent_path(), ref);
  return readIKTaskSet(path);
}

IKTaskSet readIKTaskSet(const std::string& path) {
  XmlFile f;
  detail::loadXml(path, f);
  pugi::xml_node set = findDescendant(f.doc.document_element(), "IKTaskSet");
  if (!set) throw InputError(inputMessage(path, "", "no <IKTaskSet> element"));
  return detail::readIKTaskSetElement(f, set);
}

IKSettings readIKSettings(const std::string& path) {
  IKSettings s;
  s.file = path;
  detail::ToolSettingsXml opened(path, {"InverseKinematicsTool", "COMAKInverseKinematicsTool"},
                                 "an <InverseKinematicsTool> or <COMAKInverseKinematicsTool> element", s.notes);
  const XmlFile& f = opened.xml;
  const pugi::xml_node tool = opened.tool;
  s.tool = tool.name();
  s.name = detail::nameOf(tool);
  const bool comak = s.tool == "COMAKInverseKinematicsTool";
  const auto boolean = [&](pugi::xml_node c) { return detail::childBool(f, c.parent(), c.name(), true); };
  // The secondary-constraint simulation's settings: COMAK runs a forward simulation to make the
  // functions; myoknee makes them with `passive-flexion` (a quasi-static sweep) instead.
  const auto simulationOnly = [&](pugi::xml_node c, const char* flag) {
    opened.note(c, fmt::format("{} applies to COMAK's secondary constraint simulation, which myoknee does not run "
                               "(make the functions with `myoknee passive-flexion`{}); not applied",
                               c.name(), flag));
  };

  // Every element is applied, named in `notes` as not applied (with the reason), or an error.
  for (pugi::xml_node c : tool.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string n = c.name();
    if (n == "model_file") s.modelFile = detail::fileText(tool.child("model_file"));
    else if (n == "marker_file") s.markerFile = detail::fileText(tool.child("marker_file"));
    else if (n == "coordinate_file") s.coordinateFile = detail::fileText(tool.child("coordinate_file"));
    else if (n == "output_motion_file") s.outputMotionFile = detail::fileText(tool.child("output_motion_file"));
    else if (n == "results_directory") s.resultsDirectory = detail::fileText(tool.child("results_directory"));
    else if (n == "time_range") {
      const std::vector<double> v = detail::numbers(f, c);
      if (v.size() != 2 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || v[1] < v[0])
        detail::fail(f, c, "expected two finite times, start ≤ end, found '" + detail::text(c) + "'");
      s.timeRange = std::array<double, 2>{v[0], v[1]};
    } else if (n == "accuracy" || n == "ik_accuracy") {
      // InverseKinematicsTool names them accuracy / constraint_weight; COMAK prefixes ik_.
      s.accuracy = detail::childNumber(f, tool, n.c_str(), s.accuracy);
      if (!(s.accuracy > 0) || !std::isfinite(s.accuracy)) detail::fail(f, c, "expected a positive accuracy");
      opened.note(c, fmt::format("{} {:g} is not applied: every frame is solved to myoknee's own tolerance (1e-10 on the step and the "
                                 "relative cost change), which is tighter", n, s.accuracy));
    } else if (n == "constraint_weight" || n == "ik_constraint_weight") {
      s.constraintWeight = detail::childNumber(f, tool, n.c_str(), s.constraintWeight);
      if (!(s.constraintWeight > 0)) detail::fail(f, c, "expected a positive constraint weight (or Inf)");
      if (std::isfinite(s.constraintWeight))
        opened.note(c, fmt::format("{} {:g} is not applied: couplers and locks are always enforced exactly (as with Inf)", n,
                                   s.constraintWeight));
    } else if (n == "report_errors") s.reportErrors = boolean(c);
    else if (n == "report_marker_locations") {
      if (boolean(c)) opened.note(c, "report_marker_locations is not supported: model marker locations are not written");
    } else if (n == "IKTaskSet") s.tasks = detail::readIKTaskSetElement(f, c);
    else if (comak && n == "results_prefix") s.resultsPrefix = detail::fileNameText(f, c);
    else if (comak && n == "secondary_coordinates") {
      for (const auto& p : detail::childWords(tool, "secondary_coordinates")) s.secondaryCoordinates.push_back(detail::lastPathComponent(p));
    } else if (comak && n == "secondary_coupled_coordinate")
      s.secondaryCoupledCoordinate = detail::lastPathComponent(detail::text(c));
    else if (comak && n == "secondary_constraint_function_file")
      s.secondaryConstraintFunctionFile = detail::fileText(tool.child("secondary_constraint_function_file"));
    else if (comak && n == "perform_inverse_kinematics") s.performInverseKinematics = boolean(c);
    else if (comak && n == "perform_secondary_constraint_sim") {
      if (boolean(c))
        opened.note(c, "perform_secondary_constraint_sim is not applied: myoknee does not run COMAK's forward simulation; the "
                       "functions are read from secondary_constraint_function_file (or --secondary-functions), e.g. as written by "
                       "`myoknee passive-flexion`");
    } else if (comak && n == "secondary_coupled_coordinate_start_value") simulationOnly(c, " --start");
    else if (comak && n == "secondary_coupled_coordinate_stop_value") simulationOnly(c, " --end");
    else if (comak && n == "constraint_function_num_interpolation_points") simulationOnly(c, " --step");
    else if (comak && (n == "secondary_constraint_sim_settle_threshold" || n == "secondary_constraint_sim_sweep_time" ||
                       n == "secondary_constraint_sim_integrator_accuracy" || n == "secondary_constraint_sim_internal_step_limit" ||
                       n == "print_secondary_constraint_sim_results"))
      simulationOnly(c, "");
    else if (comak && n == "constrained_model_file") {
      if (!detail::fileText(tool.child("constrained_model_file")).empty())
        opened.note(c, "constrained_model_file is not written: myoknee does not write .osim models (the couplers are added in memory)");
    } else if (n == "use_visualizer" || n == "verbose")
      opened.note(c, n + " is not used (progress goes to the log)");
    else
      detail::fail(f, c, fmt::format("unknown element of {} (myoknee applies or names every setting it knows)", s.tool));
  }
  s.modelPath = opened.resolve(s.modelFile);
  s.markerPath = opened.resolve(s.markerFile);
  s.coordinatePath = opened.resolve(s.coordinateFile);
  s.resultsDirectoryPath = opened.resolve(s.resultsDirectory);
  s.outputMotionPath = comak && !s.resultsDirectory.empty() ? detail::resolvePath(s.resultsDirectoryPath, s.outputMotionFile)
                                                            : opened.resolve(s.outputMotionFile);
  s.secondaryConstraintFunctionPath = opened.resolve(s.secondaryConstraintFunctionFile);
  return s;
}

void addSecondaryCouplers(const std::string& functionFile, const std::string& independentCoordinate, model::ModelSpec& spec,
                          const std::vector<std::string>& coordinates) {
  const std::vector<NamedFunction> functions = readFunctionSet(functionFile);
  const auto findCoordinate = [&](const std::string& n) -> const model::CoordinateSpec* {
    for (const model::CoordinateSpec& c : spec.coordinates)
      if (c.name == n) return &c;
    return nullptr;
  };
  const std::string independent = detail::lastPathComponent(independentCoordinate);
  if (!findCoordinate(independent))
    throw InputError(inputMessage(functionFile, "", fmt::format("independent coordinate '{}' is not in model '{}'", independentCoordinate, spec.name)));
  const auto add = [&](const NamedFunction& fn, const model::CoordinateSpec& c) {
    if (c.name == independent)
      throw InputError(inputMessage(functionFile, fn.name, fmt::format("coordinate '{}' cannot be coupled to itself", c.name)));
    model::CouplerConstraintSpec k;
    k.name = c.name + "_function";
    k.independentCoordinates = {independent};
    k.dependentCoordinate = c.name;
    k.function = fn.function;
    spec.couplers.push_back(std::move(k));
  };
  if (coordinates.empty()) {
    for (const NamedFunction& fn : functions) {
      const model::CoordinateSpec* c = findCoordinate(detail::lastPathComponent(fn.name));
      if (!c || !namesCoordinate(fn.name, c->joint, c->name))
        throw InputError(inputMessage(functionFile, fn.name, fmt::format("the function names a coordinate that is not in model '{}' "
                                                                         "(expected a coordinate name or /jointset/<joint>/<coordinate>)", spec.name)));
      add(fn, *c);
    }
    return;
  }
  for (const std::string& name : coordinates) {
    const model::CoordinateSpec* c = findCoordinate(detail::lastPathComponent(name));
    if (!c) throw InputError(inputMessage(functionFile, name, fmt::format("secondary coordinate '{}' is not in model '{}'", name, spec.name)));
    const NamedFunction* fn = nullptr;
    for (const NamedFunction& g : functions)
      if (namesCoordinate(g.name, c->joint, c->name)) fn = &g;
    if (!fn)
      throw InputError(inputMessage(functionFile, "FunctionSet", fmt::format("no function for secondary coordinate '{}' (named {} or {})",
                                                                             c->name, c->name, coordinatePath(c->joint, c->name))));
    add(*fn, *c);
  }
}

}  // namespace myoknee::io
