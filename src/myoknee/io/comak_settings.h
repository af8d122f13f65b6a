// OpenSim JAM's COMAKTool settings files (comak_settings.xml: ../shared/specs/comak-jam.md §1):
// every element is read, mapped to what myoknee's COMAK uses, or named in `notes` with the reason
// it does not apply; an element this reader does not know is an error (never silently ignored).
#pragma once

#include "myoknee/model/spec.h"

#include <optional>
#include <string>
#include <vector>

namespace myoknee::io {

/// COMAKCostFunctionParameter: per-actuator cost weight, desired activation and bounds, as
/// functions of time (absent: the defaults), and the Esrafilian fork's EMG weight.
struct ComakCostParameter {
  std::string actuator;  ///< the name (last component of e.g. /forceset/gasmed_r)
  std::optional<model::FunctionSpec> weight, desiredActivation, lowerBound, upperBound;
  std::optional<double> emgGammaWeight;
};

struct ComakSecondarySetting {
  std::string coordinate;  ///< the name (last component of /jointset/knee_r/knee_add_r)
  double maxChange = 0.05;
};

struct ComakToolSettings {
  std::string file;  ///< the settings file read
  /// Files as written ("" when absent) and resolved against the settings file's folder.
  std::string modelFile, coordinatesFile, externalLoadsFile, forceSetFile, resultsDirectory;
  std::string modelPath, coordinatesPath, externalLoadsPath, forceSetPath, resultsDirectoryPath;
  std::string resultsPrefix = "comak";
  bool replaceForceSet = false;
  double startTime = -1, stopTime = -1;  ///< s; −1: the coordinates' own
  double timeStep = -1;                  ///< s; −1: the coordinates' rows
  double lowpassCutoff = -1;             ///< Hz; −1: none
  std::vector<std::string> prescribed, primary;  ///< coordinate names
  std::vector<ComakSecondarySetting> secondary;
  bool settle = true;
  double settleThreshold = 1e-5;
  int maxIterations = 25;
  double udotTolerance = 1.0;
  double activationExponent = 2;
  double contactEnergyWeight = 0;
  double nonMuscleActuatorWeight = 1000;
  bool useMusclePhysiology = false;
  bool isEmgAssisted = false;
  /// myoknee's extension (JAM's JointMechanicsTool names it use_activation_dynamics): excitations as
  /// the unknowns, activations by CEINMS's filter (activation_c1, activation_c2) and shape
  /// (activation_shape_factor); absent values keep the defaults.
  bool useActivationDynamics = false;
  std::optional<double> activationC1, activationC2, activationShapeFactor;
  std::vector<ComakCostParameter> costParameters;
  /// Settings that were read but do not apply to myoknee's solver, each with the reason.
  std::vector<std::string> notes;
};

/// Reads a COMAKTool settings file. Throws InputError (file, element and line, what was expected)
/// for a missing or malformed file, no <COMAKTool>, an unknown element, a value of the wrong kind,
/// an activation_exponent other than 2 (the per-frame problem is then not a QP), a coordinate
/// listed in two classes, or an AnalysisSet with analyses in it.
ComakToolSettings readComakSettings(const std::string& path);

}  // namespace myoknee::io
