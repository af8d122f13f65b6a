// Internal to compile(): contact meshes and pairs from the spec (compile_contact.cpp).
#pragma once

#include "myoknee/model/model.h"

#include <functional>
#include <string>
#include <vector>

namespace myoknee::model::detail {

/// Where a contact mesh's frame sits: its body and X_BF.
using FramePlacer = std::function<std::pair<BodyId, SimTK::Transform>(const std::string& frame, const std::string& where)>;

/// Reads every contact mesh used by an active contact pair, builds it (model::buildContactMesh)
/// on its body, and the pairs. Throws InputError naming the mesh, its file and the model when a
/// mesh file is missing, and for a pair naming an unknown mesh.
void compileContacts(const ModelSpec& spec, const FramePlacer& place, std::vector<ContactMeshOnBody>& meshes,
                     std::vector<Contact>& contacts);

}  // namespace myoknee::model::detail
