#include "myoknee/mechanics/pressure_maps.h"

#include "myoknee/mechanics/frame_pose.h"
#include "myoknee/mechanics/kinematics.h"

#include <fmt/format.h>

#include <filesystem>

namespace myoknee::mechanics {

namespace {

std::string fileSafe(std::string s) {
  for (char& ch : s)
    if (ch == ' ' || ch == '/' || ch == '\\') ch = '_';
  return s;
}

Eigen::Vector3d toEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

}  // namespace

PressureMapSeries::PressureMapSeries(const model::Model& model, std::string dir, std::string prefix, model::Frame outputFrame,
                                     io::VtpCompression compression)
    : model_(model), dir_(std::move(dir)), prefix_(std::move(prefix)), outputFrame_(outputFrame), writer_(compression) {
  const auto& meshes = model.contactMeshes();
  std::vector<int> usedBy(meshes.size(), 0);
  for (const auto& c : model.contacts()) {
    ++usedBy[static_cast<size_t>(c.castingMesh)];
    ++usedBy[static_cast<size_t>(c.targetMesh)];
  }
  for (size_t i = 0; i < meshes.size(); ++i) {
    if (usedBy[i] == 0) continue;
    Mesh m;
    m.index = static_cast<int>(i);
    m.fileStem = fileSafe(meshes[i].mesh.name);
    int casts = 0;
    for (const auto& c : model.contacts()) casts += c.castingMesh == m.index;
    for (size_t k = 0; k < model.contacts().size(); ++k)
      if (model.contacts()[k].castingMesh == m.index)
        m.arrays.emplace_back(casts > 1 ? model.contacts()[k].parameters.name + "." : std::string(), static_cast<int>(k));
    m.posed.resize(meshes[i].mesh.vertices.size());
    meshes_.push_back(std::move(m));
  }
  cells_.reserve(3 * model.contacts().size());
  series_.reserve(meshes_.size() * 128);
}

std::string PressureMapSeries::vtpName(const Mesh& m, int frame) const {
  return fmt::format("vtp/{}_contact_{}_{}.vtp", prefix_, m.fileStem, frame);
}

std::vector<std::string> PressureMapSeries::paths(int frames) const {
  std::vector<std::string> out{(std::filesystem::path(dir_) / (prefix_ + "_contact.pvd")).string()};
  for (const Mesh& m : meshes_)
    for (int f = 0; f < frames; ++f) out.push_back((std::filesystem::path(dir_) / vtpName(m, f)).string());
  return out;
}

void PressureMapSeries::write(int frame, double time, const model::Data& data) {
  const SimTK::Transform X_FG = ~getFrameTransform(model_, data, outputFrame_);
  for (size_t part = 0; part < meshes_.size(); ++part) {
    Mesh& m = meshes_[part];
    const model::ContactMeshOnBody& cm = model_.contactMeshes()[static_cast<size_t>(m.index)];
    const SimTK::Transform X_FM = X_FG * getBodyTransform(model_, data, cm.body) * cm.X_BM;
    for (size_t v = 0; v < m.posed.size(); ++v) {
      const Eigen::Vector3d& p = cm.mesh.vertices[v];
      m.posed[v] = toEigen(X_FM * SimTK::Vec3(p[0], p[1], p[2]));
    }
    cells_.clear();
    for (const auto& [name, k] : m.arrays) {
      const model::ContactPairState& s = data.contacts[static_cast<size_t>(k)];
      cells_.push_back({name + "pressure", &s.pressure});
      cells_.push_back({name + "proximity", &s.depth});
      cells_.push_back({name + "potential_energy", &s.energy});
    }
    const std::string name = vtpName(m, frame);
    const std::string path = (std::filesystem::path(dir_) / name).string();
    writer_.write(outputs_ ? outputs_->stage(path) : path, m.posed, cm.mesh.triangles, cells_);
    series_.push_back({time, static_cast<int>(part), name});
  }
}

void PressureMapSeries::finish() const {
  const std::string path = (std::filesystem::path(dir_) / (prefix_ + "_contact.pvd")).string();
  io::writePvd(outputs_ ? outputs_->stage(path) : path, series_);
}

}  // namespace myoknee::mechanics
