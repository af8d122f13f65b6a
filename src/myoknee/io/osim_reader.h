// Internal to the .osim reader: the state shared by the parts that read the skeleton
// (osim.cpp), the paths and wrap objects (osim_paths.cpp) and the force elements
// (osim_forces.cpp).
#pragma once

#include "myoknee/io/osim_xml.h"
#include "myoknee/model/spec.h"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace myoknee::io::detail {

/// A reference to a frame, body or contact mesh that is checked once the whole file is read.
struct PendingRef {
  std::string name;     ///< resolved spec name
  pugi::xml_node node;  ///< element that made the reference, for the error message
};

/// What the readers of one file share.
struct OsimContext {
  OsimContext(const XmlFile& file, model::ModelSpec& out, std::filesystem::path dir)
      : xml(file), spec(out), modelDir(std::move(dir)) {}

  const XmlFile& xml;
  model::ModelSpec& spec;
  std::filesystem::path modelDir;
  int version = 40000;
  std::vector<PendingRef> frameRefs;  ///< frame/body references to check
  std::vector<PendingRef> meshRefs;   ///< contact mesh references to check
  std::vector<PendingRef> wrapRefs;   ///< wrap object references (PathWrap) to check

  bool isV3() const { return version < 40000; }
};

/// Resolves an OpenSim 4 socket path to a spec frame name: "/ground" -> "ground",
/// "/bodyset/femur_r" -> "femur_r", anything else -> its absolute component path (the name of
/// a FrameSpec). Relative paths are taken from `ownerPath`. The reference is checked later.
std::string resolveFrame(OsimContext& ctx, pugi::xml_node node, const std::string& ref, const std::string& ownerPath);

/// The frame an element is attached to: <socket_parent_frame> (4.x) or <body> (3.x).
std::string attachedFrame(OsimContext& ctx, pugi::xml_node element, const std::string& ownerPath);

/// Reads a <WrapObjectSet> whose objects are fixed on `frame` (a body or frame name).
void readWrapObjectSet(OsimContext& ctx, pugi::xml_node set, const std::string& frame);

/// Reads a <GeometryPath> (path points and wraps). `ownerPath` is the component path of the force.
model::PathSpec readGeometryPath(OsimContext& ctx, pugi::xml_node path, const std::string& ownerPath);

/// Reads one force element of a ForceSet and appends it to the spec; throws InputError for
/// a type the reader does not support.
void readForce(OsimContext& ctx, pugi::xml_node force);

/// Reads a Smith2018ContactMesh (from a ContactGeometrySet or a <components> list).
void readContactMesh(OsimContext& ctx, pugi::xml_node mesh, const std::string& ownerPath);

/// Checks that every recorded frame, wrap object and contact mesh reference names something in the spec.
void checkReferences(OsimContext& ctx);

}  // namespace myoknee::io::detail
