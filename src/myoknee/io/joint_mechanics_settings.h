// OpenSim JAM's JointMechanicsTool settings files (joint_mechanics_settings.xml, OpenSim 4.0 and
// 4.6 layouts: ../shared/specs/comak-jam.md): every element is read and either mapped onto what
// myoknee's joint-mechanics outputs do (which contact pairs and ligaments are written, the frame
// the pressure maps are posed in, whether maps are written) or named in `notes` with the reason it
// does not apply; an element this reader does not know, or a value it cannot honour, is an error.
#pragma once

#include <string>
#include <vector>

namespace myoknee::io {

/// A component selection of the tool: 'all', 'none' or a list of component paths.
struct ComponentSelection {
  bool all = true;                 ///< 'all' (then `names` is empty)
  std::vector<std::string> names;  ///< the listed components' names (last path element); empty and !all: 'none'
  bool none() const { return !all && names.empty(); }
};

struct JointMechanicsToolSettings {
  std::string file;  ///< the settings file read
  /// Files as written ("" when absent) and resolved against the settings file's folder.
  std::string modelFile, statesFile, resultsDirectory;
  std::string modelPath, statesPath, resultsDirectoryPath;
  std::string resultsBasename;
  double startTime = -1, stopTime = -1, resampleStepSize = -1, lowpassCutoff = -1;
  bool normalizeToCycle = false;
  ComponentSelection contacts;                          ///< default 'all'
  ComponentSelection ligaments{false, {}}, muscles{false, {}};  ///< default 'none'
  bool allContactOutputs = true, allLigamentOutputs = true;      ///< 'all' (false: 'none')
  /// The frame the maps are posed in (output_position_frame = output_orientation_frame, or the
  /// OpenSim 4.0 output_frame = output_origin); "ground" by default.
  std::string outputFrame = "ground";
  bool writeVtpFiles = true;
  /// Settings that were read but do not apply to myoknee's outputs, each with the reason.
  std::vector<std::string> notes;
};

/// Reads a JointMechanicsTool settings file. Throws InputError (file, element and line, what was
/// expected) for a missing or malformed file, no <JointMechanicsTool>, an unknown element, a value
/// of the wrong kind, a list of output names in contact_outputs or ligament_outputs (only 'all' or
/// 'none'), contact_mesh_properties other than 'none', position and orientation frames that differ,
/// or an analysis other than ForceReporter in the AnalysisSet.
JointMechanicsToolSettings readJointMechanicsSettings(const std::string& path);

}  // namespace myoknee::io
