// Reading OpenSim JAM JointMechanicsTool settings files.
#include "myoknee/io/joint_mechanics_settings.h"

#include "myoknee/error.h"
#include "myoknee/io/osim_xml.h"
#include "myoknee/io/tool_settings_xml.h"

#include <fmt/format.h>

#include <filesystem>

namespace myoknee::io {
namespace {

using detail::XmlFile;

/// 'all', 'none' or a list of component paths (their last path elements kept).
ComponentSelection selection(pugi::xml_node node) {
  const std::vector<std::string> words = detail::childWords(node.parent(), node.name());
  ComponentSelection s;
  if (words.size() == 1 && words[0] == "all") return s;
  s.all = false;
  if (words.empty() || (words.size() == 1 && words[0] == "none")) return s;
  for (const std::string& w : words) s.names.push_back(detail::lastPathComponent(w));
  return s;
}

/// 'all' (true) or 'none' (false) for an outputs element; a list of output names is an error.
bool allOrNone(const XmlFile& f, pugi::xml_node node) {
  const std::vector<std::string> words = detail::childWords(node.parent(), node.name());
  if (words.size() == 1 && words[0] == "all") return true;
  if (words.empty() || (words.size() == 1 && words[0] == "none")) return false;
  detail::fail(f, node, "'all' or 'none' (myoknee writes every output of a selected component; a list of output names is not supported)");
}

}  // namespace

JointMechanicsToolSettings readJointMechanicsSettings(const std::string& path) {
  JointMechanicsToolSettings s;
  s.file = path;
  detail::ToolSettingsXml opened(path, {"JointMechanicsTool"},
                                 "a <JointMechanicsTool> element (an OpenSim JAM joint-mechanics settings file)", s.notes);
  const XmlFile& f = opened.xml;
  const pugi::xml_node tool = opened.tool;
  std::string positionFrame, orientationFrame;
  pugi::xml_node positionNode, orientationNode;

  for (pugi::xml_node c : tool.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string n = c.name();
    if (n == "model_file") {
      s.modelFile = detail::fileText(c);
      if (!s.modelFile.empty()) opened.note(c, "model_file is not read: the joint mechanics are evaluated on the model this run uses");
    } else if (n == "states_file" || n == "input_states_file") {
      s.statesFile = detail::fileText(c);
      if (!s.statesFile.empty()) opened.note(c, n + " is not read: the joint mechanics are evaluated at this run's own solution");
    } else if (n == "results_directory") {
      s.resultsDirectory = detail::fileText(c);
      opened.note(c, "results_directory does not apply: the joint-mechanics files go with the run's other outputs (--out)");
    } else if (n == "results_file_basename") {
      s.resultsBasename = detail::text(c);
      opened.note(c, "results_file_basename does not apply: the files are named with the run's prefix (--prefix)");
    } else if (n == "start_time" || n == "stop_time" || n == "resample_step_size") {
      (n == "start_time" ? s.startTime : n == "stop_time" ? s.stopTime : s.resampleStepSize) = detail::oneNumber(f, c);
      opened.note(c, n + " does not apply: the joint mechanics are reported at every frame of the run");
    } else if (n == "normalize_to_cycle") {
      s.normalizeToCycle = detail::boolValue(f, c);
      if (s.normalizeToCycle)
        opened.note(c, "normalize_to_cycle is not applied: the tables are written at the run's frames (myoknee score --align percent resamples to 101 points)");
    } else if (n == "lowpass_filter_frequency") {
      s.lowpassCutoff = detail::oneNumber(f, c);
      if (s.lowpassCutoff > 0) opened.note(c, "lowpass_filter_frequency is not applied to the solution (the run's coordinates are filtered once, --lowpass)");
    } else if (n == "print_processed_kinematics") {
      if (detail::boolValue(f, c)) opened.note(c, "print_processed_kinematics: the processed kinematics are the run's <prefix>_values.sto");
    } else if (n == "use_muscle_physiology") {
      opened.note(c, "use_muscle_physiology does not apply: contact, ligaments and poses do not depend on the muscle model "
                     "(COMAK's muscle forces are in <prefix>_force.sto)");
    } else if (n == "contacts") {
      s.contacts = selection(c);
    } else if (n == "contact_outputs") {
      s.allContactOutputs = allOrNone(f, c);
    } else if (n == "contact_mesh_properties") {
      const std::vector<std::string> words = detail::childWords(tool, "contact_mesh_properties");
      if (!(words.empty() || (words.size() == 1 && words[0] == "none")))
        detail::fail(f, c, "'none' (per-triangle mesh properties are not written to the maps)");
    } else if (n == "ligaments") {
      s.ligaments = selection(c);
    } else if (n == "ligament_outputs") {
      s.allLigamentOutputs = allOrNone(f, c);
    } else if (n == "muscles") {
      s.muscles = selection(c);
      if (!s.muscles.none())
        opened.note(c, "muscles: JAM's per-muscle outputs are not written here; COMAK's <prefix>_activations.sto and _force.sto hold every muscle");
    } else if (n == "muscle_outputs") {
      (void)allOrNone(f, c);
    } else if (n == "attached_geometry_bodies") {
      if (!selection(c).none()) opened.note(c, "attached_geometry_bodies: bone meshes are not written to the maps (only the contact meshes)");
    } else if (n == "output_position_frame" || n == "output_origin") {
      positionFrame = detail::text(c);
      positionNode = c;
    } else if (n == "output_orientation_frame" || n == "output_frame") {
      orientationFrame = detail::text(c);
      orientationNode = c;
    } else if (n == "write_vtp_files") {
      s.writeVtpFiles = detail::boolValue(f, c);
    } else if (n == "vtp_file_format") {
      const std::string v = detail::text(c);
      if (v != "binary" && v != "ascii") detail::fail(f, c, "binary or ascii, found '" + v + "'");
      if (v == "ascii") opened.note(c, "vtp_file_format ascii: the maps are written binary (zlib-compressed), which ParaView reads alike");
    } else if (n == "write_h5_file") {
      if (detail::boolValue(f, c)) opened.note(c, "write_h5_file: no HDF5 file is written (myoknee has no HDF5 writer); the .sto tables hold the same data");
    } else if (n == "h5_states_data" || n == "h5_kinematics_data") {
      (void)detail::boolValue(f, c);
    } else if (n == "write_transforms_file") {
      if (detail::boolValue(f, c))
        opened.note(c, "write_transforms_file: body transforms are not written; --frame-pose CHILD:PARENT writes the pose of any frame in another");
    } else if (n == "output_transforms_file_type") {
      const std::string v = detail::text(c);
      if (v != "sto" && v != "csv") detail::fail(f, c, "sto or csv, found '" + v + "'");
    } else if (n == "use_visualizer") {
      if (detail::boolValue(f, c)) opened.note(c, "use_visualizer is not used");
    } else if (n == "AnalysisSet") {
      for (pugi::xml_node o : c.child("objects").children()) {
        if (o.type() != pugi::node_element) continue;
        if (std::string(o.name()) != "ForceReporter")
          detail::fail(f, o, "only a ForceReporter in the JointMechanicsTool's AnalysisSet (other analyses are not supported)");
        opened.note(o, "ForceReporter: the actuator forces are COMAK's <prefix>_force.sto; contact and ligament forces are in the joint-mechanics tables");
      }
    } else {
      detail::fail(f, c, "unknown element of JointMechanicsTool");
    }
  }
  // One output frame: position and orientation from the same frame.
  if (positionFrame.empty()) positionFrame = orientationFrame;
  if (orientationFrame.empty()) orientationFrame = positionFrame;
  if (positionFrame != orientationFrame)
    detail::fail(f, positionNode ? positionNode : orientationNode,
                 fmt::format("the same frame for position and orientation (found '{}' and '{}'): the maps are posed in one frame",
                             positionFrame, orientationFrame));
  if (!positionFrame.empty()) s.outputFrame = positionFrame;
  if (!s.allContactOutputs) s.contacts = ComponentSelection{false, {}};
  if (!s.allLigamentOutputs) s.ligaments = ComponentSelection{false, {}};
  s.modelPath = opened.resolve(s.modelFile);
  s.statesPath = opened.resolve(s.statesFile);
  s.resultsDirectoryPath = opened.resolve(s.resultsDirectory);
  return s;
}

}  // namespace myoknee::io
