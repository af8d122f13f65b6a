// Reading OpenSim JAM COMAKTool settings files.
#include "myoknee/io/comak_settings.h"

#include "myoknee/error.h"
#include "myoknee/io/osim_xml.h"
#include "myoknee/io/tool_settings_xml.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

namespace myoknee::io {
namespace {

using detail::XmlFile;

std::vector<std::string> coordinateNames(pugi::xml_node node) {
  std::vector<std::string> out;
  for (const std::string& w : detail::childWords(node.parent(), node.name())) out.push_back(detail::lastPathComponent(w));
  return out;
}

/// The elements of a Set (<objects> children), failing on any other element type.
template <class F>
void forObjects(const XmlFile& f, pugi::xml_node set, const char* type, F&& each) {
  for (pugi::xml_node child : set.children()) {
    if (child.type() != pugi::node_element) continue;
    const std::string n = child.name();
    if (n == "groups") continue;
    if (n != "objects") detail::fail(f, child, std::string("expected <objects> in ") + set.name());
    for (pugi::xml_node o : child.children()) {
      if (o.type() != pugi::node_element) continue;
      if (std::string(o.name()) != type) detail::fail(f, o, std::string("expected <") + type + ">, found <" + o.name() + ">");
      each(o);
    }
  }
}

ComakSecondarySetting readSecondary(detail::ToolSettingsXml& opened, pugi::xml_node node) {
  const XmlFile& f = opened.xml;
  ComakSecondarySetting s;
  for (pugi::xml_node c : node.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string n = c.name();
    if (n == "coordinate") s.coordinate = detail::lastPathComponent(detail::text(c));
    else if (n == "max_change") s.maxChange = detail::oneNumber(f, c);
    else if (n == "comak_damping") opened.note(c, "comak_damping (OpenSim JAM 2020) is not applied: the model's own damping "
                                                  "(SpringGeneralizedForce viscosity, ligament damping) acts through q̇ = Δq/Δt");
    else detail::fail(f, c, "unknown element of COMAKSecondaryCoordinate (expected coordinate, max_change)");
  }
  if (s.coordinate.empty()) s.coordinate = detail::nameOf(node);
  if (s.coordinate.empty()) detail::fail(f, node, "a COMAKSecondaryCoordinate needs a <coordinate>");
  if (!(s.maxChange > 0)) detail::fail(f, node, "max_change must be > 0");
  return s;
}

ComakCostParameter readCostParameter(const XmlFile& f, pugi::xml_node node) {
  ComakCostParameter p;
  for (pugi::xml_node c : node.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string n = c.name();
    const std::string property = detail::nameOf(c);
    if (n == "actuator") {
      p.actuator = detail::lastPathComponent(detail::text(c));
    } else if (n == "emg_gamma_weight") {
      p.emgGammaWeight = detail::oneNumber(f, c);
    } else if (detail::isFunctionType(n)) {
      std::optional<model::FunctionSpec>* slot = property == "weight"                    ? &p.weight
                                                 : property == "desired_activation"      ? &p.desiredActivation
                                                 : property == "activation_lower_bound"  ? &p.lowerBound
                                                 : property == "activation_upper_bound"  ? &p.upperBound
                                                                                         : nullptr;
      if (!slot)
        detail::fail(f, c, "a function property of COMAKCostFunctionParameter is weight, desired_activation, "
                           "activation_lower_bound or activation_upper_bound (found name='" + property + "')");
      *slot = detail::parseFunction(f, c);
    } else if (n == "weight" || n == "desired_activation" || n == "activation_lower_bound" || n == "activation_upper_bound") {
      // OpenSim 3 layout: <weight><Constant>…</Constant></weight>.
      pugi::xml_node fn = detail::findFunction(node, n.c_str());
      if (!fn) detail::fail(f, c, "expected a Function element (e.g. <Constant>) in <" + n + ">");
      (n == "weight" ? p.weight : n == "desired_activation" ? p.desiredActivation : n == "activation_lower_bound" ? p.lowerBound : p.upperBound) =
          detail::parseFunction(f, fn);
    } else {
      detail::fail(f, c, "unknown element of COMAKCostFunctionParameter (expected actuator, weight, desired_activation, "
                         "activation_lower_bound, activation_upper_bound, emg_gamma_weight)");
    }
  }
  if (p.actuator.empty()) p.actuator = detail::nameOf(node);
  if (p.actuator.empty()) detail::fail(f, node, "a COMAKCostFunctionParameter needs an <actuator>");
  return p;
}

}  // namespace

ComakToolSettings readComakSettings(const std::string& path) {
  ComakToolSettings s;
  s.file = path;
  detail::ToolSettingsXml opened(path, {"COMAKTool"}, "a <COMAKTool> element (an OpenSim JAM COMAK settings file)", s.notes);
  const XmlFile& f = opened.xml;
  std::vector<std::string> ipopt;

  for (pugi::xml_node c : opened.tool.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string n = c.name();
    if (n == "model_file") s.modelFile = detail::fileText(c);
    else if (n == "coordinates_file") s.coordinatesFile = detail::fileText(c);
    else if (n == "external_loads_file") s.externalLoadsFile = detail::fileText(c);
    else if (n == "force_set_file") s.forceSetFile = detail::fileText(c);
    else if (n == "results_directory") s.resultsDirectory = detail::fileText(c);
    else if (n == "results_prefix") s.resultsPrefix = detail::fileNameText(f, c);
    else if (n == "replace_force_set") s.replaceForceSet = detail::boolValue(f, c);
    else if (n == "start_time") s.startTime = detail::oneNumber(f, c);
    else if (n == "stop_time") s.stopTime = detail::oneNumber(f, c);
    else if (n == "time_step") s.timeStep = detail::oneNumber(f, c);
    else if (n == "lowpass_filter_frequency") s.lowpassCutoff = detail::oneNumber(f, c);
    else if (n == "prescribed_coordinates") s.prescribed = coordinateNames(c);
    else if (n == "primary_coordinates") s.primary = coordinateNames(c);
    else if (n == "COMAKSecondaryCoordinateSet")
      forObjects(f, c, "COMAKSecondaryCoordinate", [&](pugi::xml_node o) { s.secondary.push_back(readSecondary(opened, o)); });
    else if (n == "COMAKCostFunctionParameterSet")
      forObjects(f, c, "COMAKCostFunctionParameter", [&](pugi::xml_node o) { s.costParameters.push_back(readCostParameter(f, o)); });
    else if (n == "settle_secondary_coordinates_at_start") s.settle = detail::boolValue(f, c);
    else if (n == "settle_threshold") s.settleThreshold = detail::oneNumber(f, c);
    else if (n == "max_iterations") s.maxIterations = detail::wholeNumber(f, c, detail::oneNumber(f, c));
    else if (n == "udot_tolerance") s.udotTolerance = detail::oneNumber(f, c);
    else if (n == "activation_exponent") {
      s.activationExponent = detail::oneNumber(f, c);
      if (s.activationExponent != 2)
        detail::fail(f, c, "activation_exponent 2 (myoknee solves each frame as a quadratic program; other exponents are not supported)");
    } else if (n == "contact_energy_weight") s.contactEnergyWeight = detail::oneNumber(f, c);
    else if (n == "non_muscle_actuator_weight") s.nonMuscleActuatorWeight = detail::oneNumber(f, c);
    else if (n == "use_muscle_physiology") s.useMusclePhysiology = detail::boolValue(f, c);
    else if (n == "is_emg_assisted") s.isEmgAssisted = detail::boolValue(f, c);
    else if (n == "use_activation_dynamics") s.useActivationDynamics = detail::boolValue(f, c);
    else if (n == "activation_c1" || n == "activation_c2") {
      const double v = detail::oneNumber(f, c);
      if (!(v > -1 && v < 1)) detail::fail(f, c, "an activation filter coefficient in (-1, 1)");
      (n == "activation_c1" ? s.activationC1 : s.activationC2) = v;
    } else if (n == "activation_shape_factor") s.activationShapeFactor = detail::oneNumber(f, c);
    else if (n == "emg_file") {
      if (!detail::fileText(c).empty()) opened.note(c, "emg_file is not read (the Esrafilian fork declares it and never reads it): give --emg and --map");
    } else if (n == "settle_accuracy" || n == "settle_internal_step_limit")
      opened.note(c, n + " does not apply: the settle is a static equilibrium solve (Newton with the analytic contact stiffness), not a forward simulation");
    else if (n == "print_settle_sim_results" || n == "settle_sim_results_directory" || n == "settle_sim_results_prefix")
      opened.note(c, n + " does not apply: the settle is reported in the log and the convergence file");
    else if (n == "udot_worse_case_tolerance")
      opened.note(c, "udot_worse_case_tolerance does not apply: a frame that does not converge is reported as such, never replaced by another iterate");
    else if (n == "unit_udot_epsilon" || n == "optimization_scale_delta_coord")
      opened.note(c, n + " does not apply: muscle and reserve columns are exact, the secondary columns use the analytic contact stiffness");
    else if (n.rfind("ipopt_", 0) == 0)
      ipopt.push_back(n);
    else if (n == "print_processed_input_kinematics" || n == "use_visualizer" || n == "verbose" || n == "model_assembly_accuracy")
      opened.note(c, n + " is not used");
    else if (n == "AnalysisSet") {
      for (pugi::xml_node o : c.child("objects").children())
        if (o.type() == pugi::node_element) detail::fail(f, o, "analyses in COMAK's AnalysisSet are not supported (run them on the outputs)");
    } else
      detail::fail(f, c, "unknown element of COMAKTool");
  }

  if (!ipopt.empty()) {
    std::string names;
    for (const auto& n : ipopt) names += (names.empty() ? "" : ", ") + n;
    s.notes.push_back(fmt::format("{}: {} do not apply: each frame is solved by myoknee's own QP solver, not IPOPT", path, names));
  }
  // A coordinate in one class only.
  std::map<std::string, std::string> classOf;
  const auto claim = [&](const std::string& coordinate, const std::string& cls) {
    auto [it, added] = classOf.emplace(coordinate, cls);
    if (!added)
      throw InputError(inputMessage(path, "COMAKTool", fmt::format("coordinate '{}' listed as {} and as {}", coordinate, it->second, cls)));
  };
  for (const auto& c : s.prescribed) claim(c, "prescribed");
  for (const auto& c : s.primary) claim(c, "primary");
  for (const auto& c : s.secondary) claim(c.coordinate, "secondary");
  if (!s.useActivationDynamics && (s.activationC1 || s.activationC2 || s.activationShapeFactor))
    throw InputError(inputMessage(path, "COMAKTool", "activation_c1, activation_c2 and activation_shape_factor need "
                                                     "<use_activation_dynamics>true</use_activation_dynamics>"));

  s.modelPath = opened.resolve(s.modelFile);
  s.coordinatesPath = opened.resolve(s.coordinatesFile);
  s.externalLoadsPath = opened.resolve(s.externalLoadsFile);
  s.forceSetPath = opened.resolve(s.forceSetFile);
  s.resultsDirectoryPath = opened.resolve(s.resultsDirectory);
  return s;
}

}  // namespace myoknee::io
