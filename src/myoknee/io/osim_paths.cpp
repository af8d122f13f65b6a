// Geometry paths (path points, conditional and moving points, path wraps) and wrap objects of
// an .osim, in the OpenSim 4.x and 3.x layouts.
#include "myoknee/io/osim_reader.h"

#include <cstring>

namespace myoknee::io::detail {

using model::PathPointSpec;
using model::WrapObjectSpec;

void readWrapObjectSet(OsimContext& ctx, pugi::xml_node set, const std::string& frame) {
  for (pugi::xml_node node : set.child("objects").children()) {
    if (node.type() != pugi::node_element) continue;
    const std::string type = node.name();
    WrapObjectSpec w;
    w.name = nameOf(node);
    w.frame = frame;
    if (type == "WrapEllipsoid") {
      w.kind = WrapObjectSpec::Kind::Ellipsoid;
      w.dimensions = childVec3(ctx.xml, node, "dimensions", model::Vec3::Zero());
    } else if (type == "WrapCylinder") {
      w.kind = WrapObjectSpec::Kind::Cylinder;
      w.radius = childNumber(ctx.xml, node, "radius", 0.0);
      w.length = childNumber(ctx.xml, node, "length", 0.0);
    } else if (type == "WrapSphere") {
      w.kind = WrapObjectSpec::Kind::Sphere;
      w.radius = childNumber(ctx.xml, node, "radius", 0.0);
    } else if (type == "WrapTorus") {
      w.kind = WrapObjectSpec::Kind::Torus;
      w.innerRadius = childNumber(ctx.xml, node, "inner_radius", 0.0);
      w.outerRadius = childNumber(ctx.xml, node, "outer_radius", 0.0);
    } else {
      fail(ctx.xml, node, "unknown wrap object type '" + type +
                              "'; expected one of WrapEllipsoid, WrapCylinder, WrapSphere, WrapTorus");
    }
    w.translation = childVec3(ctx.xml, node, "translation", model::Vec3::Zero());
    w.xyzBodyRotation = childVec3(ctx.xml, node, "xyz_body_rotation", model::Vec3::Zero());
    if (const std::string q = childText(node, "quadrant"); !q.empty()) w.quadrant = q;
    w.active = childBool(ctx.xml, node, "active", true);
    ctx.spec.wrapObjects.push_back(std::move(w));
  }
}

namespace {

// The coordinate of a conditional or moving point: 3.x <coordinate> or 4.x <socket_coordinate>
// (a component path whose last part is the coordinate name).
std::string pointCoordinate(pugi::xml_node node, const char* v3, const char* v4) {
  if (const std::string s = childText(node, v4); !s.empty()) return lastPathComponent(s);
  return childText(node, v3);
}

PathPointSpec readPathPoint(OsimContext& ctx, pugi::xml_node node, const std::string& ownerPath) {
  const std::string type = node.name();
  PathPointSpec p;
  p.name = nameOf(node);
  const std::string path = ownerPath + "/" + p.name;
  p.frame = attachedFrame(ctx, node, path);
  p.location = childVec3(ctx.xml, node, "location", model::Vec3::Zero());
  if (type == "PathPoint") {
    p.kind = PathPointSpec::Kind::Fixed;
  } else if (type == "ConditionalPathPoint") {
    p.kind = PathPointSpec::Kind::Conditional;
    p.coordinate = pointCoordinate(node, "coordinate", "socket_coordinate");
    if (p.coordinate.empty()) fail(ctx.xml, node, "ConditionalPathPoint without a coordinate");
    const pugi::xml_node r = node.child("range");
    const auto v = r ? numbers(ctx.xml, r) : std::vector<double>{};
    if (v.size() != 2) fail(ctx.xml, node, "ConditionalPathPoint needs a range of 2 numbers");
    p.rangeMin = v[0];
    p.rangeMax = v[1];
  } else if (type == "MovingPathPoint") {
    p.kind = PathPointSpec::Kind::Moving;
    // Each location component is a function of its own coordinate; absent ones stay fixed.
    struct Axis { const char* fn; const char* c3; const char* c4; std::optional<model::FunctionSpec>* f; std::string* c; };
    const Axis axes[3] = {{"x_location", "x_coordinate", "socket_x_coordinate", &p.xLocation, &p.xCoordinate},
                          {"y_location", "y_coordinate", "socket_y_coordinate", &p.yLocation, &p.yCoordinate},
                          {"z_location", "z_coordinate", "socket_z_coordinate", &p.zLocation, &p.zCoordinate}};
    for (const Axis& a : axes) {
      if (const pugi::xml_node fn = findFunction(node, a.fn)) {
        *a.f = parseFunction(ctx.xml, fn);
        *a.c = pointCoordinate(node, a.c3, a.c4);
        if (a.c->empty()) fail(ctx.xml, fn, std::string(a.fn) + " without its coordinate");
      }
    }
  } else {
    fail(ctx.xml, node, "unknown path point type '" + type +
                            "'; expected one of PathPoint, ConditionalPathPoint, MovingPathPoint");
  }
  return p;
}

}  // namespace

model::PathSpec readGeometryPath(OsimContext& ctx, pugi::xml_node gp, const std::string& ownerPath) {
  model::PathSpec path;
  const std::string gpPath = ownerPath + "/" + (nameOf(gp).empty() ? std::string("geometrypath") : nameOf(gp));
  for (pugi::xml_node node : gp.child("PathPointSet").child("objects").children())
    if (node.type() == pugi::node_element) path.points.push_back(readPathPoint(ctx, node, gpPath));
  if (path.points.size() < 2) fail(ctx.xml, gp, "a path needs at least 2 points");
  for (pugi::xml_node node : gp.child("PathWrapSet").child("objects").children()) {
    if (node.type() != pugi::node_element) continue;
    if (std::strcmp(node.name(), "PathWrap") != 0) fail(ctx.xml, node, "expected a PathWrap in the PathWrapSet");
    model::PathWrapSpec w;
    w.wrapObject = childText(node, "wrap_object");
    if (w.wrapObject.empty()) fail(ctx.xml, node, "PathWrap without a wrap_object");
    ctx.wrapRefs.push_back({w.wrapObject, node.child("wrap_object")});
    if (const std::string m = childText(node, "method"); !m.empty()) w.method = m;
    if (const pugi::xml_node r = node.child("range")) {
      const auto v = numbers(ctx.xml, r);
      if (v.size() != 2) fail(ctx.xml, r, "range needs 2 numbers");
      w.rangeBegin = wholeNumber(ctx.xml, r, v[0]);
      w.rangeEnd = wholeNumber(ctx.xml, r, v[1]);
    }
    path.wraps.push_back(std::move(w));
  }
  return path;
}

}  // namespace myoknee::io::detail
