// The outputs of the joint mechanics at a run's kinematics that `contact` and `comak` both offer:
// --frame-pose (<prefix>_frame_poses.sto: a frame's pose in another at every frame) and --vtp
// (ParaView pressure maps: vtp/<prefix>_contact_<mesh>_<frame>.vtp and <prefix>_contact.pvd, posed
// in --vtp-frame; --vtp-uncompressed). The options are declared once here, and the files are
// checked and staged in the command's output set before any computing (io/output_set.h).
#pragma once

#include "myoknee/io/output_set.h"
#include "myoknee/mechanics/joint_mechanics.h"
#include "myoknee/mechanics/pressure_maps.h"
#include "myoknee/model/frame_table.h"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace myoknee::cli {

/// The options as parsed.
struct JointMechanicsOutputOptions {
  std::vector<std::string> framePoses;  ///< --frame-pose CHILD_FRAME:PARENT_FRAME (repeatable)
  bool vtp = false;                     ///< --vtp
  std::string vtpFrame;                 ///< --vtp-frame ("": the command's default)
  bool vtpUncompressed = false;         ///< --vtp-uncompressed
};

/// Declares --frame-pose, --vtp, --vtp-frame and --vtp-uncompressed on `cmd`; `mapsAt` says where
/// the maps are taken (e.g. "at the solution"; "" for the given kinematics).
void addJointMechanicsOutputOptions(CLI::App* cmd, JointMechanicsOutputOptions& options, const std::string& mapsAt);

/// The frame-pose table and the pressure maps of one run.
class JointMechanicsOutputs {
 public:
  /// Reads the frame poses into js.framePoses and, when there is any, adds `framePoseFile()` to
  /// `outputs`. With `vtp`: the maps posed in `vtpFrame` (`vtpFrameSource` names where the frame
  /// came from in an error, e.g. "--vtp-frame"), staged into `outputs`. Throws InputError for an
  /// unknown frame, a bad CHILD:PARENT, or maps of a model without contact.
  JointMechanicsOutputs(const model::Model& model, const JointMechanicsOutputOptions& options, bool vtp, const std::string& vtpFrame,
                        const std::string& vtpFrameSource, const std::string& dir, const std::string& prefix, io::OutputSet& outputs,
                        mechanics::JointMechanicsSettings& js);

  /// "<dir>/<prefix>_frame_poses.sto", or "" without --frame-pose.
  const std::string& framePoseFile() const { return framePoseFile_; }
  bool maps() const { return maps_.has_value(); }
  /// Adds the map files of `frames` frames to the output set (once the frame count is known).
  void addMapFiles(int frames);
  /// The per-frame action of mechanics::calcJointMechanics: writes the frame's maps.
  void writeFrame(int frame, double time, const model::Data& data);
  /// Writes the maps' .pvd series.
  void finish() const;

 private:
  model::FrameTable frames_;
  io::OutputSet& outputs_;
  std::string framePoseFile_;
  std::optional<mechanics::PressureMapSeries> maps_;
};

}  // namespace myoknee::cli
