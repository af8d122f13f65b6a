#include "myoknee/model/compile_contact.h"

#include "myoknee/error.h"
#include "myoknee/model/contact_mesh.h"

#include <fmt/format.h>

#include <map>

namespace myoknee::model::detail {
namespace {

/// OpenSim's orientation convention: body-fixed x-y-z rotation sequence.
SimTK::Rotation bodyFixedXYZ(const model::Vec3& a) {
  return SimTK::Rotation(SimTK::BodyRotationSequence, a[0], SimTK::XAxis, a[1], SimTK::YAxis, a[2], SimTK::ZAxis);
}

/// The largest extent a contact mesh of a joint can have [m]: articular and implant surfaces are a
/// few centimetres across; a mesh written in millimetres (read as metres, 1000× its size) contacted
/// nothing and gave 0 N without a word.
constexpr double kMaxContactMeshExtent = 1.0;

/// Throws InputError naming the mesh and its file when its bounding box is larger than
/// kMaxContactMeshExtent along any axis (OpenSim meshes are in metres).
void requireJointSizedMesh(const ModelSpec& spec, const ContactMeshSpec& ms, const std::string& where) {
  if (ms.mesh->vertices.empty()) return;
  Eigen::Vector3d lo = ms.mesh->vertices.front(), hi = lo;
  for (const auto& v : ms.mesh->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double extent = (hi - lo).maxCoeff();
  if (extent > kMaxContactMeshExtent)
    throw InputError(inputMessage(spec.file, where, fmt::format("contact mesh '{}' ({}) is {:.4g} m across, not a joint's (at most {:g} m): "
                                                              "is it in millimetres? OpenSim meshes are in metres",
                                                              ms.name, ms.meshFile, extent, kMaxContactMeshExtent)));
}

ContactMeshOnBody compileMesh(const ModelSpec& spec, const ContactMeshSpec& ms, const FramePlacer& place) {
  const std::string where = ms.source.xmlPath.empty() ? "Smith2018ContactMesh '" + ms.name + "'" : ms.source.xmlPath;
  if (!ms.mesh)
    throw InputError(inputMessage(spec.file, where,
                                  fmt::format("contact mesh '{}' of model '{}': mesh file '{}' not found", ms.name,
                                              spec.name, ms.meshFile)));
  requireJointSizedMesh(spec, ms, where);
  ContactMeshProperties props;
  props.elasticModulus = ms.elasticModulus;
  props.poissonsRatio = ms.poissonsRatio;
  props.thickness = ms.thickness;
  props.useVariableThickness = ms.useVariableThickness;
  props.minThickness = ms.minThickness;
  props.maxThickness = ms.maxThickness;
  if (ms.useVariableThickness) {
    if (!ms.backMesh)
      throw InputError(inputMessage(spec.file, where,
                                    fmt::format("contact mesh '{}' of model '{}': use_variable_thickness needs "
                                                "mesh_back_file, and '{}' was not found",
                                                ms.name, spec.name, ms.meshBackFile)));
  }
  ContactMeshOnBody out;
  out.mesh = buildContactMesh(ms.name, *ms.mesh, props, ms.useVariableThickness ? ms.backMesh.get() : nullptr);
  const auto [body, X_BF] = place(ms.frame, where);
  out.body = body;
  out.X_BM = X_BF * SimTK::Transform(bodyFixedXYZ(ms.orientation),
                                     SimTK::Vec3(ms.translation[0], ms.translation[1], ms.translation[2]));
  return out;
}

}  // namespace

void compileContacts(const ModelSpec& spec, const FramePlacer& place, std::vector<ContactMeshOnBody>& meshes,
                     std::vector<Contact>& contacts) {
  std::map<std::string, const ContactMeshSpec*> byName;
  for (const auto& ms : spec.contactMeshes) byName[ms.name] = &ms;
  std::map<std::string, int> compiled;
  auto meshIndex = [&](const std::string& name, const ContactForceSpec& cs) {
    if (auto it = compiled.find(name); it != compiled.end()) return it->second;
    auto it = byName.find(name);
    if (it == byName.end())
      throw InputError(inputMessage(spec.file, cs.source.xmlPath,
                                    fmt::format("contact '{}' names an unknown contact mesh '{}'", cs.name, name)));
    meshes.push_back(compileMesh(spec, *it->second, place));
    const int k = static_cast<int>(meshes.size()) - 1;
    compiled[name] = k;
    return k;
  };
  for (const auto& cs : spec.contacts) {
    if (!cs.appliesForce) continue;
    Contact c;
    c.parameters.name = cs.name;
    c.parameters.law = cs.formulation == "nonlinear" ? FoundationLaw::Nonlinear : FoundationLaw::Linear;
    c.parameters.lumped = cs.useLumpedModel;
    c.parameters.minProximity = cs.minProximity;
    c.parameters.maxProximity = cs.maxProximity;
    c.castingMesh = meshIndex(cs.castingMesh, cs);
    c.targetMesh = meshIndex(cs.targetMesh, cs);
    contacts.push_back(std::move(c));
  }
}

}  // namespace myoknee::model::detail
