// OpenSim ExternalLoads (.xml, OpenSim 3 and 4 formats) and their data files.
#pragma once

#include "myoknee/io/table.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace myoknee::io {

/// One ExternalForce: columns <forceIdentifier>{x,y,z}, <pointIdentifier>{x,y,z} and
/// <torqueIdentifier>{x,y,z} of the data table, applied to a body, expressed in named frames.
struct ExternalForceSpec {
  std::string name;
  std::string appliedToBody;
  std::string forceExpressedIn = "ground";
  std::string pointExpressedIn = "ground";
  std::string forceIdentifier, pointIdentifier, torqueIdentifier;
  std::string dataSourceName;
  /// False when the file disables the force (OpenSim 4 <appliesForce>false, OpenSim 3
  /// <isDisabled>true). Disabled forces are kept but their columns are not looked up.
  bool enabled = true;
  /// Column indices in ExternalLoads::data of the x, y, z components (-1 when the identifier is
  /// empty or the force is disabled). Resolved as identifier+"x|y|z", else identifier+"_x|_y|_z",
  /// else OpenSim's rule: exactly three columns whose labels start with the identifier.
  std::array<int, 3> forceColumns{-1, -1, -1}, pointColumns{-1, -1, -1}, torqueColumns{-1, -1, -1};
  bool hasPoint() const { return !pointIdentifier.empty(); }
  bool hasTorque() const { return !torqueIdentifier.empty(); }
};

/// An ExternalLoads file with its data table read and checked: every identifier's x/y/z
/// columns exist in the data table.
struct ExternalLoads {
  std::string file;                       ///< the .xml
  std::string name;                       ///< name attribute of <ExternalLoads> (may be empty)
  int version = 0;                        ///< OpenSimDocument Version (e.g. 20302, 40000), 0 if absent
  std::string dataFile;                   ///< resolved data file path
  std::string kinematicsFile;             ///< external_loads_model_kinematics_file as written (may be empty)
  double lowpassCutoffForLoadKinematics = -1;
  std::vector<ExternalForceSpec> forces;
  Table data;
  std::vector<std::string> warnings;      ///< e.g. data file found beside the .xml, not at its written path
};

/// Reads an ExternalLoads .xml. The datafile path is resolved relative to the .xml; where it
/// does not exist (e.g. an absolute Windows path) the same file name beside the .xml is used
/// with a warning. `dataFileOverride` (the CLI's --grf) replaces the datafile entirely.
/// Throws InputError naming the file and element when the data file cannot be found or a
/// column an ExternalForce needs is missing.
ExternalLoads readExternalLoads(const std::string& path,
                                const std::optional<std::string>& dataFileOverride = std::nullopt);

/// Sets the x/y/z column indices of every enabled force from its identifiers (readExternalLoads
/// does this; call it after building an ExternalLoads in code). Throws InputError naming the
/// force and the missing column.
void resolveExternalForceColumns(ExternalLoads& loads);

/// Writes an OpenSim 4 ExternalLoads .xml naming `dataFileName` as its <datafile> (relative to
/// the .xml), atomically. The data table itself is written separately (writeSto).
void writeExternalLoads(const ExternalLoads& loads, const std::string& path, const std::string& dataFileName);

}  // namespace myoknee::io
