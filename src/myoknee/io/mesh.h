// Triangle meshes: STL (ASCII and binary), VTK XML PolyData (.vtp, ASCII arrays), Wavefront .obj.
#pragma once

#include "myoknee/model/triangle_mesh.h"

#include <string>

namespace myoknee::io {

/// Reads a mesh, choosing the format by extension (.stl, .vtp, .obj; case-insensitive).
/// Throws InputError (file, what is wrong) for a missing file, an unknown extension, a
/// truncated binary STL, or indices out of range.
model::TriangleMesh readMesh(const std::string& path);

/// Writes a mesh as a binary STL, atomically.
void writeStl(const model::TriangleMesh& mesh, const std::string& path);

}  // namespace myoknee::io
