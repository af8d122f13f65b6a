#include "joint_mechanics_outputs.h"

#include "myoknee/error.h"

#include <spdlog/spdlog.h>

#include <filesystem>

namespace myoknee::cli {

void addJointMechanicsOutputOptions(CLI::App* cmd, JointMechanicsOutputOptions& o, const std::string& mapsAt) {
  cmd->add_option("--frame-pose", o.framePoses,
                  "CHILD_FRAME:PARENT_FRAME (repeatable): write the child's pose in the parent (translations, body-fixed x-y-z "
                  "angles) to <prefix>_frame_poses.sto");
  cmd->add_flag("--vtp", o.vtp,
                "Also write pressure maps" + (mapsAt.empty() ? std::string() : " " + mapsAt) +
                    ": binary vtp/<prefix>_contact_<mesh>_<frame>.vtp (every contact mesh posed in --vtp-frame) and "
                    "<prefix>_contact.pvd");
  cmd->add_option("--vtp-frame", o.vtpFrame, "Frame the maps are posed in (JAM's output_position_frame; default ground)");
  cmd->add_flag("--vtp-uncompressed", o.vtpUncompressed, "Write the maps' arrays raw (default: zlib, vtkZLibDataCompressor)");
}

JointMechanicsOutputs::JointMechanicsOutputs(const model::Model& model, const JointMechanicsOutputOptions& o, bool vtp,
                                             const std::string& vtpFrame, const std::string& vtpFrameSource, const std::string& dir,
                                             const std::string& prefix, io::OutputSet& outputs, mechanics::JointMechanicsSettings& js)
    : frames_(model), outputs_(outputs) {
  for (const auto& w : frames_.warnings()) spdlog::debug("{}", w);
  for (const auto& fp : o.framePoses) js.framePoses.push_back(mechanics::parseFramePose(frames_, fp, "--frame-pose"));
  if (!js.framePoses.empty()) {
    framePoseFile_ = (std::filesystem::path(dir) / (prefix + "_frame_poses.sto")).string();
    outputs.add(framePoseFile_);
  }
  if (!vtp) return;
  if (model.contacts().empty()) throw InputError(inputMessage(model.spec().file, "ForceSet", "--vtp: the model has no active contact force"));
  maps_.emplace(model, dir, prefix, frames_.require(vtpFrame, vtpFrameSource),
                o.vtpUncompressed ? io::VtpCompression::None : io::VtpCompression::ZLib);
  maps_->stageInto(outputs);
}

void JointMechanicsOutputs::addMapFiles(int frames) {
  if (maps_)
    for (const auto& p : maps_->paths(frames)) outputs_.add(p);
}

void JointMechanicsOutputs::writeFrame(int frame, double time, const model::Data& data) {
  if (maps_) maps_->write(frame, time, data);
}

void JointMechanicsOutputs::finish() const {
  if (maps_) maps_->finish();
}

}  // namespace myoknee::cli
