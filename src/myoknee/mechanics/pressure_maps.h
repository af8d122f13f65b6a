// Pressure-map series for ParaView: at each frame every contact mesh of the model (casting and
// target meshes alike) posed in one output frame (ground by default; JAM's output_position_frame
// and output_orientation_frame), one binary .vtp per mesh and frame (io/contact_vtp.h), and one
// .pvd listing them with a part per mesh, so ParaView shows the knee moving.
#pragma once

#include "myoknee/io/contact_vtp.h"
#include "myoknee/io/output_set.h"
#include "myoknee/model/data.h"
#include "myoknee/model/frame_table.h"

#include <string>
#include <vector>

namespace myoknee::mechanics {

class PressureMapSeries {
 public:
  /// Files go to `dir`/vtp/<prefix>_contact_<mesh>_<frame>.vtp (zlib-compressed by default) and
  /// `dir`/<prefix>_contact.pvd.
  PressureMapSeries(const model::Model& model, std::string dir, std::string prefix, model::Frame outputFrame,
                    io::VtpCompression compression = io::VtpCompression::ZLib);

  /// Every path write() and finish() will write for `frames` frames (to check before writing).
  std::vector<std::string> paths(int frames) const;
  /// Poses every mesh at data's positions and writes its map. Casting meshes carry the CellData
  /// pressure [Pa], proximity [m] and potential_energy [J] of their pair (prefixed `<force>.` when
  /// a mesh casts in several pairs); target-only meshes carry none.
  void write(int frame, double time, const model::Data& data);
  /// Writes the .pvd of the frames written so far.
  void finish() const;
  /// Stage every file in `outputs` (written to outputs.stage(path), renamed by its commit()).
  void stageInto(io::OutputSet& outputs) { outputs_ = &outputs; }

 private:
  struct Mesh {
    int index = -1;  ///< into Model::contactMeshes()
    std::string fileStem;
    std::vector<std::pair<std::string, int>> arrays;  ///< (name prefix, contact pair) for each pair it casts in
    std::vector<Eigen::Vector3d> posed;
  };
  std::string vtpName(const Mesh& m, int frame) const;

  const model::Model& model_;
  std::string dir_, prefix_;
  model::Frame outputFrame_;
  std::vector<Mesh> meshes_;
  std::vector<io::CellArray> cells_;
  io::ContactVtpWriter writer_;
  std::vector<io::PvdEntry> series_;
  io::OutputSet* outputs_ = nullptr;
};

}  // namespace myoknee::mechanics
