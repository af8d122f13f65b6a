// The .osim reader: document checks, bodies, frames, joints, coordinates, coupler constraints
// and markers, for OpenSim 4.x and 3.x layouts. Paths and wrap objects are in osim_paths.cpp,
// force elements and contact meshes in osim_forces.cpp.
#include "myoknee/io/osim.h"

#include "myoknee/error.h"
#include "myoknee/io/osim_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>

namespace myoknee::io {

namespace fs = std::filesystem;
using namespace detail;
using model::FrameSpec;
using model::JointSpec;
using model::JointType;
using model::MotionType;

namespace detail {

std::string resolveFrame(OsimContext& ctx, pugi::xml_node node, const std::string& ref, const std::string& ownerPath) {
  if (ref.empty()) fail(ctx.xml, node, "empty frame reference");
  const std::string abs = absoluteComponentPath(ownerPath, ref);
  std::string name = abs;
  if (abs == "/ground") name = "ground";
  else if (abs.rfind("/bodyset/", 0) == 0 && abs.find('/', 9) == std::string::npos) name = abs.substr(9);
  ctx.frameRefs.push_back({name, node});
  return name;
}

std::string attachedFrame(OsimContext& ctx, pugi::xml_node element, const std::string& ownerPath) {
  if (const pugi::xml_node s = element.child("socket_parent_frame"))
    return resolveFrame(ctx, s, text(s), ownerPath);
  if (const pugi::xml_node b = element.child("body")) {
    const std::string name = text(b);
    if (name.empty()) fail(ctx.xml, b, "empty <body>");
    ctx.frameRefs.push_back({name, b});
    return name;
  }
  fail(ctx.xml, element, "expected <socket_parent_frame> or <body>");
}

void checkReferences(OsimContext& ctx) {
  std::set<std::string> frames{"ground"};
  for (const auto& b : ctx.spec.bodies) frames.insert(b.name);
  for (const auto& f : ctx.spec.frames) frames.insert(f.name);
  for (const auto& r : ctx.frameRefs)
    if (!frames.count(r.name)) fail(ctx.xml, r.node, "no body or frame '" + r.name + "' in the model");
  std::set<std::string> wraps;
  for (const auto& w : ctx.spec.wrapObjects) wraps.insert(w.name);
  for (const auto& r : ctx.wrapRefs)
    if (!wraps.count(r.name)) fail(ctx.xml, r.node, "no wrap object '" + r.name + "' in the model");
  std::set<std::string> meshes;
  for (const auto& m : ctx.spec.contactMeshes) meshes.insert(m.name);
  for (const auto& r : ctx.meshRefs)
    if (!meshes.count(r.name)) fail(ctx.xml, r.node, "no contact mesh '" + r.name + "' in the model");
}

}  // namespace detail

namespace {

constexpr const char* kJointTypes = "CustomJoint, WeldJoint, PinJoint";

// The display mesh of a body or frame: record it, warn when it cannot be found.
void addDisplayMesh(OsimContext& ctx, const std::string& owner, const std::string& file,
                    std::vector<std::string>& meshFiles) {
  if (file.empty()) return;
  const std::string found = findMesh(ctx.modelDir, file);
  meshFiles.push_back(found.empty() ? file : found);
  if (found.empty())
    ctx.spec.warnings.push_back(ctx.xml.path + ": " + owner + ": display mesh '" + file +
                                "' not found beside the model or in its Geometry folder");
}

// Several missing display meshes become one warning (GC5 misses 21): "N display meshes not
// found ...: file (owner), ...". One stays as it is.
void groupMissingDisplayMeshes(const std::string& path, std::vector<std::string>& warnings) {
  const std::string mark = ": display mesh '", tail = "' not found beside the model or in its Geometry folder";
  std::vector<std::string> missing, kept;
  for (const auto& w : warnings) {
    const auto at = w.find(mark);
    const bool isMesh = at != std::string::npos && w.rfind(path + ": ", 0) == 0 && at > path.size() + 2 && w.size() >= tail.size() && w.compare(w.size() - tail.size(), tail.size(), tail) == 0;
    if (!isMesh) {
      kept.push_back(w);
      continue;
    }
    const std::string owner = w.substr(path.size() + 2, at - path.size() - 2);
    const std::string file = w.substr(at + mark.size(), w.size() - tail.size() - at - mark.size());
    missing.push_back(file + " (" + owner + ")");
  }
  if (missing.size() < 2) return;
  std::string list;
  for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
  kept.push_back(path + ": " + std::to_string(missing.size()) +
                 " display meshes not found beside the model or in its Geometry folder (drawing only, nothing computed uses them): " + list);
  warnings = kept;
}

// Mesh elements of <attached_geometry> and <components> of a 4.x body or frame.
void readMeshElements(OsimContext& ctx, pugi::xml_node list, const std::string& owner,
                      std::vector<std::string>& meshFiles) {
  for (pugi::xml_node g : list.children("Mesh")) addDisplayMesh(ctx, owner, childText(g, "mesh_file"), meshFiles);
}

void readOffsetFrame(OsimContext& ctx, pugi::xml_node node, const std::string& ownerPath);

// The <components> of a 4.x body, frame or ground: frames, meshes, contact meshes.
void readComponents(OsimContext& ctx, pugi::xml_node components, const std::string& ownerPath,
                    const std::string& owner, std::vector<std::string>& meshFiles) {
  for (pugi::xml_node c : components.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string type = c.name();
    if (type == "PhysicalOffsetFrame") readOffsetFrame(ctx, c, ownerPath);
    else if (type == "Mesh") addDisplayMesh(ctx, owner, childText(c, "mesh_file"), meshFiles);
    else if (type == "Smith2018ContactMesh") readContactMesh(ctx, c, ownerPath);
    else if (type == "Brick" || type == "Sphere" || type == "Cylinder" || type == "Ellipsoid" ||
             type == "FrameGeometry" || type == "Arrow" || type == "Cone" || type == "Torus") continue;
    else
      ctx.spec.warnings.push_back(ctx.xml.path + ": " + where(ctx.xml, c) + ": component type '" + type +
                                  "' ignored");
  }
}

// A 4.x PhysicalOffsetFrame owned by `ownerPath` (a joint, body, frame or ground).
void readOffsetFrame(OsimContext& ctx, pugi::xml_node node, const std::string& ownerPath) {
  FrameSpec fr;
  const std::string path = ownerPath + "/" + nameOf(node);
  fr.name = path;
  const pugi::xml_node parent = node.child("socket_parent");
  if (!parent) fail(ctx.xml, node, "PhysicalOffsetFrame without <socket_parent>");
  fr.parent = resolveFrame(ctx, parent, text(parent), path);
  fr.translation = childVec3(ctx.xml, node, "translation", model::Vec3::Zero());
  fr.orientation = childVec3(ctx.xml, node, "orientation", model::Vec3::Zero());
  const std::string owner = "frame '" + path + "'";
  readMeshElements(ctx, node.child("attached_geometry"), owner, fr.meshFiles);
  std::vector<std::string> meshes;
  ctx.spec.frames.push_back(fr);
  const std::size_t index = ctx.spec.frames.size() - 1;
  readComponents(ctx, node.child("components"), path, owner, meshes);
  if (const pugi::xml_node w = node.child("WrapObjectSet")) readWrapObjectSet(ctx, w, path);
  auto& stored = ctx.spec.frames[index].meshFiles;
  stored.insert(stored.end(), meshes.begin(), meshes.end());
}

// A coordinate of a joint (4.x <coordinates> or 3.x <CoordinateSet>).
model::CoordinateSpec readCoordinate(OsimContext& ctx, pugi::xml_node node, const std::string& joint) {
  model::CoordinateSpec c;
  c.name = nameOf(node);
  if (c.name.empty()) fail(ctx.xml, node, "Coordinate without a name");
  c.joint = joint;
  c.defaultValue = childNumber(ctx.xml, node, "default_value", 0.0);
  c.defaultSpeed = childNumber(ctx.xml, node, "default_speed_value", 0.0);
  if (const pugi::xml_node r = node.child("range")) {
    const auto v = numbers(ctx.xml, r);
    if (v.size() != 2) fail(ctx.xml, r, "range needs 2 numbers (min max)");
    if (v[0] > v[1]) fail(ctx.xml, r, "range minimum is greater than its maximum");
    c.rangeMin = v[0];
    c.rangeMax = v[1];
  }
  c.clamped = childBool(ctx.xml, node, "clamped", false);
  c.locked = childBool(ctx.xml, node, "locked", false);
  c.prescribed = childBool(ctx.xml, node, "prescribed", false);
  if (const pugi::xml_node fn = findFunction(node, "prescribed_function")) c.prescribedFunction = parseFunction(ctx.xml, fn);
  if (c.prescribed && !c.prescribedFunction) fail(ctx.xml, node, "prescribed coordinate without a prescribed_function");
  return c;
}

// The TransformAxis index of rotation1..3, translation1..3.
int axisIndex(const std::string& name) {
  static const char* names[6] = {"rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"};
  for (int i = 0; i < 6; ++i)
    if (name == names[i]) return i;
  return -1;
}

// Axes of a joint without a SpatialTransform: x y z rotations and translations, all zero.
void defaultAxes(JointSpec& j) {
  for (int i = 0; i < 6; ++i) {
    j.axes[i].axis = model::Vec3::Unit(i % 3);
    j.axes[i].function = model::FunctionSpec::constant(0.0);
  }
}

// The SpatialTransform of a CustomJoint.
void readSpatialTransform(OsimContext& ctx, pugi::xml_node joint, JointSpec& j) {
  const pugi::xml_node st = joint.child("SpatialTransform");
  if (!st) fail(ctx.xml, joint, "CustomJoint without a <SpatialTransform>");
  for (pugi::xml_node ax : st.children("TransformAxis")) {
    const int i = axisIndex(nameOf(ax));
    if (i < 0) fail(ctx.xml, ax, "TransformAxis name must be rotation1..3 or translation1..3");
    model::TransformAxisSpec& a = j.axes[i];
    a.coordinates = childWords(ax, "coordinates");
    for (const auto& c : a.coordinates)
      if (std::find(j.coordinates.begin(), j.coordinates.end(), c) == j.coordinates.end())
        fail(ctx.xml, ax, "coordinate '" + c + "' is not a coordinate of joint '" + j.name + "'");
    a.axis = childVec3(ctx.xml, ax, "axis", a.axis);
    if (a.axis.norm() == 0.0) fail(ctx.xml, ax, "axis must not be zero");
    if (const pugi::xml_node fn = findFunction(ax, "function")) a.function = parseFunction(ctx.xml, fn);
    else a.function = a.coordinates.empty() ? model::FunctionSpec::constant(0.0) : model::FunctionSpec::linear(1.0, 0.0);
  }
}

// Motion types derived as OpenSim 4 (CustomJoint) does, axis by axis in order: an axis whose
// function is a LinearFunction of slope ±1 makes the coordinate Rotational (axes 1–3) or
// Translational (axes 4–6), overriding what earlier axes said; any other function makes it
// Coupled unless an earlier axis already made it pure. So a coordinate that drives a rotation
// through a SimmSpline (lenhart2015's ankle_flex_l) is Coupled, and OpenSim neither converts it
// from degrees nor names its generalized force "_moment".
void deriveMotionTypes(const JointSpec& j, std::vector<model::CoordinateSpec>& coords,
                       const std::vector<bool>& explicitType) {
  for (std::size_t k = 0; k < coords.size(); ++k) {
    enum class Mt { Undefined, Rotational, Translational, Coupled } mt = Mt::Undefined;
    for (int i = 0; i < 6; ++i) {
      const auto& ax = j.axes[i];
      if (std::find(ax.coordinates.begin(), ax.coordinates.end(), coords[k].name) == ax.coordinates.end()) continue;
      const auto& f = ax.function;
      const bool pure = f.kind == model::FunctionSpec::Kind::Linear && f.coefficients.size() == 2 &&
                        (f.coefficients[0] == 1.0 || f.coefficients[0] == -1.0);
      if (pure) mt = i < 3 ? Mt::Rotational : Mt::Translational;
      else if (mt == Mt::Undefined) mt = Mt::Coupled;
    }
    const MotionType derived = mt == Mt::Translational ? MotionType::Translational
                               : mt == Mt::Coupled     ? MotionType::Coupled
                                                       : MotionType::Rotational;
    // OpenSim 4 ignores a 3.x model's declared motion_type; myoknee keeps it as motionType (the
    // 3.x rule, its ID column names and reserves) and the derived one for OpenSim 4's files.
    coords[k].opensim4MotionType = derived;
    if (!explicitType[k]) coords[k].motionType = derived;
  }
}

// The coordinates, axes and motion types of one joint element of either version.
void readJointBody(OsimContext& ctx, pugi::xml_node node, pugi::xml_node coordList, JointSpec& j) {
  std::vector<model::CoordinateSpec> coords;
  std::vector<bool> explicitType;
  for (pugi::xml_node c : coordList.children("Coordinate")) {
    coords.push_back(readCoordinate(ctx, c, j.name));
    const std::string mt = childText(c, "motion_type");
    explicitType.push_back(!mt.empty());
    if (mt == "rotational") coords.back().motionType = MotionType::Rotational;
    else if (mt == "translational") coords.back().motionType = MotionType::Translational;
    else if (mt == "coupled") coords.back().motionType = MotionType::Coupled;
    else if (!mt.empty()) fail(ctx.xml, c.child("motion_type"), "motion_type must be rotational, translational or coupled");
    j.coordinates.push_back(coords.back().name);
  }
  defaultAxes(j);
  const std::string type = node.name();
  if (type == "CustomJoint") {
    j.type = JointType::Custom;
    readSpatialTransform(ctx, node, j);
  } else if (type == "PinJoint") {
    j.type = JointType::Pin;
    if (coords.size() != 1) fail(ctx.xml, node, "PinJoint needs exactly one coordinate");
    // A pin rotates about the z axis of its frames: rotation1 carries the coordinate.
    j.axes[0].axis = model::Vec3::UnitZ();
    j.axes[0].coordinates = {coords[0].name};
    j.axes[0].function = model::FunctionSpec::linear(1.0, 0.0);
    j.axes[1].axis = model::Vec3::UnitX();
    j.axes[2].axis = model::Vec3::UnitY();
  } else {
    j.type = JointType::Weld;
    if (!coords.empty()) fail(ctx.xml, node, "WeldJoint must have no coordinates");
  }
  deriveMotionTypes(j, coords, explicitType);
  for (auto& c : coords) ctx.spec.coordinates.push_back(std::move(c));
}

bool supportedJoint(const std::string& type) { return type == "CustomJoint" || type == "WeldJoint" || type == "PinJoint"; }

// A joint of the 4.x JointSet.
void readJoint4(OsimContext& ctx, pugi::xml_node node) {
  const std::string type = node.name();
  if (!supportedJoint(type)) fail(ctx.xml, node, "unknown joint type '" + type + "'; expected one of " + kJointTypes);
  JointSpec j;
  j.name = nameOf(node);
  j.source = {ctx.xml.path, xmlPath(node)};
  const std::string path = "/jointset/" + j.name;
  for (pugi::xml_node f : node.child("frames").children()) {
    if (f.type() != pugi::node_element) continue;
    if (std::strcmp(f.name(), "PhysicalOffsetFrame") != 0) fail(ctx.xml, f, "expected a PhysicalOffsetFrame in <frames>");
    readOffsetFrame(ctx, f, path);
  }
  const pugi::xml_node pf = node.child("socket_parent_frame"), cf = node.child("socket_child_frame");
  if (!pf || !cf) fail(ctx.xml, node, "joint needs <socket_parent_frame> and <socket_child_frame>");
  j.parentFrame = resolveFrame(ctx, pf, text(pf), path);
  j.childFrame = resolveFrame(ctx, cf, text(cf), path);
  readJointBody(ctx, node, node.child("coordinates"), j);
  ctx.spec.joints.push_back(std::move(j));
}

// The joint of a 3.x body (<Joint><CustomJoint ...>), with its two implicit frames.
void readJoint3(OsimContext& ctx, pugi::xml_node jointProp, const std::string& child) {
  pugi::xml_node node;
  for (pugi::xml_node c = jointProp.first_child(); c; c = c.next_sibling())
    if (c.type() == pugi::node_element) { node = c; break; }
  if (!node) fail(ctx.xml, jointProp, "body '" + child + "' has no joint");
  const std::string type = node.name();
  if (!supportedJoint(type)) fail(ctx.xml, node, "unknown joint type '" + type + "'; expected one of " + kJointTypes);
  if (childBool(ctx.xml, node, "reverse", false))
    fail(ctx.xml, node.child("reverse"), "reversed joints (<reverse>true</reverse>) are not supported");
  JointSpec j;
  j.name = nameOf(node);
  j.source = {ctx.xml.path, xmlPath(node)};
  const std::string parent = childText(node, "parent_body");
  if (parent.empty()) fail(ctx.xml, node, "joint without <parent_body>");
  ctx.frameRefs.push_back({parent, node.child("parent_body")});
  // OpenSim 3 joint frames become offset frames named as OpenSim 4 would name them.
  FrameSpec pf{"/jointset/" + j.name + "/" + parent + "_offset", parent,
               childVec3(ctx.xml, node, "location_in_parent", model::Vec3::Zero()),
               childVec3(ctx.xml, node, "orientation_in_parent", model::Vec3::Zero()), {}};
  FrameSpec cf{"/jointset/" + j.name + "/" + child + "_offset", child,
               childVec3(ctx.xml, node, "location", model::Vec3::Zero()),
               childVec3(ctx.xml, node, "orientation", model::Vec3::Zero()), {}};
  j.parentFrame = pf.name;
  j.childFrame = cf.name;
  ctx.spec.frames.push_back(pf);
  ctx.spec.frames.push_back(cf);
  readJointBody(ctx, node, node.child("CoordinateSet").child("objects"), j);
  ctx.spec.joints.push_back(std::move(j));
}

// Mass properties shared by both versions; inertia as 6 values (4.x) or inertia_xx.. (3.x).
void readMassProperties(OsimContext& ctx, pugi::xml_node node, model::BodySpec& b) {
  b.mass = childNumber(ctx.xml, node, "mass", 0.0);
  if (!std::isfinite(b.mass)) fail(ctx.xml, node.child("mass"), "mass must be a finite number");
  if (b.mass < 0) fail(ctx.xml, node.child("mass"), "mass must not be negative");
  b.massCenter = childVec3(ctx.xml, node, "mass_center", model::Vec3::Zero());
  if (!b.massCenter.allFinite()) fail(ctx.xml, node.child("mass_center"), "mass_center must be 3 finite numbers");
  if (const pugi::xml_node in = node.child("inertia")) {
    const auto v = numbers(ctx.xml, in);
    if (v.size() != 6 && v.size() != 3) fail(ctx.xml, in, "inertia needs 6 numbers (Ixx Iyy Izz Ixy Ixz Iyz)");
    for (std::size_t i = 0; i < v.size(); ++i) b.inertia[i] = v[i];
  } else {
    const char* names[6] = {"inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_xz", "inertia_yz"};
    for (int i = 0; i < 6; ++i) b.inertia[i] = childNumber(ctx.xml, node, names[i], 0.0);
  }
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(b.inertia[i]))
      fail(ctx.xml, node.child("inertia") ? node.child("inertia") : node, "inertia must be finite numbers");
}

// 3.x display geometry: VisibleObject/GeometrySet/objects/DisplayGeometry, or geometry_files.
void readVisibleObject(OsimContext& ctx, pugi::xml_node vis, const std::string& owner, std::vector<std::string>& meshFiles) {
  for (pugi::xml_node g : vis.child("GeometrySet").child("objects").children("DisplayGeometry"))
    addDisplayMesh(ctx, owner, childText(g, "geometry_file"), meshFiles);
  for (const auto& file : childWords(vis, "geometry_files")) addDisplayMesh(ctx, owner, file, meshFiles);
}

void readBodies(OsimContext& ctx, pugi::xml_node bodySet) {
  for (pugi::xml_node node : bodySet.child("objects").children()) {
    if (node.type() != pugi::node_element) continue;
    if (std::strcmp(node.name(), "Body") != 0) fail(ctx.xml, node, "expected a Body in the BodySet");
    const std::string name = nameOf(node);
    if (name.empty()) fail(ctx.xml, node, "Body without a name");
    // OpenSim 3 lists ground as a body without a joint: it stays implicit here.
    if (ctx.isV3() && name == "ground") {
      if (const pugi::xml_node w = node.child("WrapObjectSet")) readWrapObjectSet(ctx, w, "ground");
      continue;
    }
    model::BodySpec b;
    b.name = name;
    b.source = {ctx.xml.path, xmlPath(node)};
    readMassProperties(ctx, node, b);
    const std::string owner = "body '" + name + "'";
    readMeshElements(ctx, node.child("attached_geometry"), owner, b.meshFiles);
    readVisibleObject(ctx, node.child("VisibleObject"), owner, b.meshFiles);
    const std::size_t index = ctx.spec.bodies.size();
    ctx.spec.bodies.push_back(b);
    std::vector<std::string> meshes;
    readComponents(ctx, node.child("components"), "/bodyset/" + name, owner, meshes);
    if (const pugi::xml_node w = node.child("WrapObjectSet")) readWrapObjectSet(ctx, w, name);
    if (ctx.isV3()) readJoint3(ctx, node.child("Joint"), name);
    auto& stored = ctx.spec.bodies[index].meshFiles;
    stored.insert(stored.end(), meshes.begin(), meshes.end());
  }
}

void readConstraints(OsimContext& ctx, pugi::xml_node set) {
  for (pugi::xml_node node : set.child("objects").children()) {
    if (node.type() != pugi::node_element) continue;
    const std::string type = node.name();
    if (type != "CoordinateCouplerConstraint")
      fail(ctx.xml, node, "unknown constraint type '" + type + "'; expected one of CoordinateCouplerConstraint");
    model::CouplerConstraintSpec c;
    c.name = nameOf(node);
    c.independentCoordinates = childWords(node, "independent_coordinate_names");
    c.dependentCoordinate = childText(node, "dependent_coordinate_name");
    if (c.independentCoordinates.empty() || c.dependentCoordinate.empty())
      fail(ctx.xml, node, "coupler needs independent_coordinate_names and dependent_coordinate_name");
    const pugi::xml_node fn = findFunction(node, "coupled_coordinates_function");
    if (!fn) fail(ctx.xml, node, "coupler without a coupled_coordinates_function");
    c.function = parseFunction(ctx.xml, fn);
    c.scaleFactor = childNumber(ctx.xml, node, "scale_factor", 1.0);
    c.enabled = childBool(ctx.xml, node, "isEnforced", true) && !childBool(ctx.xml, node, "isDisabled", false);
    ctx.spec.couplers.push_back(std::move(c));
  }
}

// Markers of a MarkerSet element (inside a model or in a separate file).
std::vector<model::MarkerSpec> readMarkers(OsimContext& ctx, pugi::xml_node set) {
  std::vector<model::MarkerSpec> out;
  for (pugi::xml_node node : set.child("objects").children()) {
    if (node.type() != pugi::node_element) continue;
    if (std::strcmp(node.name(), "Marker") != 0) fail(ctx.xml, node, "expected a Marker in the MarkerSet");
    model::MarkerSpec m;
    m.name = nameOf(node);
    m.frame = attachedFrame(ctx, node, "/markerset/" + m.name);
    m.location = childVec3(ctx.xml, node, "location", model::Vec3::Zero());
    m.fixed = childBool(ctx.xml, node, "fixed", false);
    out.push_back(std::move(m));
  }
  return out;
}

// The OpenSimDocument root with a supported Version, or a bare root of the expected name.
pugi::xml_node documentChild(const XmlFile& xml, const char* expected, int* version) {
  const pugi::xml_node root = xml.doc.document_element();
  if (std::strcmp(root.name(), expected) == 0) return root;
  if (std::strcmp(root.name(), "OpenSimDocument") != 0)
    fail(xml, root, std::string("expected <OpenSimDocument> or <") + expected + "> as the root element");
  const pugi::xml_attribute va = root.attribute("Version");
  char* end = nullptr;
  const long v = std::strtol(va.value(), &end, 10);
  if (!va || end == va.value() || *end != '\0')
    fail(xml, root, "OpenSimDocument has no numeric Version attribute");
  if (v < 30000 || v > 40600)
    fail(xml, root, "unsupported OpenSim document Version " + std::to_string(v) + "; expected 30000 to 40600");
  if (version) *version = static_cast<int>(v);
  const pugi::xml_node child = root.child(expected);
  if (!child) fail(xml, root, std::string("no <") + expected + "> element in the document");
  return child;
}

}  // namespace

model::ModelSpec readOsim(const std::string& path) {
  XmlFile xml;
  loadXml(path, xml);
  model::ModelSpec spec;
  OsimContext ctx(xml, spec, fs::path(path).parent_path());
  const pugi::xml_node m = documentChild(xml, "Model", &ctx.version);
  if (xml.doc.document_element() == m) fail(xml, m, "a model file needs the <OpenSimDocument Version=...> root");
  spec.name = nameOf(m);
  spec.file = path;
  spec.openSimVersion = ctx.version;
  spec.geometryDir = fs::is_directory(ctx.modelDir / "Geometry") ? (ctx.modelDir / "Geometry").string() : ctx.modelDir.string();
  spec.gravity = childVec3(xml, m, "gravity", spec.gravity);

  // Ground (4.x) may own frames and geometry.
  if (const pugi::xml_node g = m.child("Ground")) {
    std::vector<std::string> meshes;
    readComponents(ctx, g.child("components"), "/ground", "ground", meshes);
    if (const pugi::xml_node w = g.child("WrapObjectSet")) readWrapObjectSet(ctx, w, "ground");
  }
  if (const pugi::xml_node b = m.child("BodySet")) readBodies(ctx, b);
  else fail(xml, m, "model without a <BodySet>");
  if (!ctx.isV3()) {
    for (pugi::xml_node j : m.child("JointSet").child("objects").children())
      if (j.type() == pugi::node_element) readJoint4(ctx, j);
  }
  if (const pugi::xml_node c = m.child("ConstraintSet")) readConstraints(ctx, c);
  for (pugi::xml_node f : m.child("ForceSet").child("objects").children())
    if (f.type() == pugi::node_element) readForce(ctx, f);
  if (const pugi::xml_node ms = m.child("MarkerSet")) spec.markers = readMarkers(ctx, ms);
  for (pugi::xml_node c : m.child("ContactGeometrySet").child("objects").children()) {
    if (c.type() != pugi::node_element) continue;
    if (std::strcmp(c.name(), "Smith2018ContactMesh") == 0) readContactMesh(ctx, c, "/contactgeometryset");
    else spec.warnings.push_back(path + ": " + where(xml, c) + ": contact geometry type '" + c.name() + "' ignored");
  }
  {
    std::vector<std::string> meshes;
    readComponents(ctx, m.child("components"), "", "model", meshes);
  }
  checkReferences(ctx);
  groupMissingDisplayMeshes(path, spec.warnings);
  return spec;
}

void readMarkerSet(const std::string& path, model::ModelSpec& spec) {
  XmlFile xml;
  loadXml(path, xml);
  OsimContext ctx(xml, spec, fs::path(path).parent_path());
  const pugi::xml_node set = documentChild(xml, "MarkerSet", nullptr);
  auto markers = readMarkers(ctx, set);
  checkReferences(ctx);
  spec.markers = std::move(markers);
}

void readActuatorForceSet(const std::string& path, model::ModelSpec& spec) {
  XmlFile xml;
  loadXml(path, xml);
  OsimContext ctx(xml, spec, fs::path(path).parent_path());
  const pugi::xml_node set = documentChild(xml, "ForceSet", nullptr);
  std::set<std::string> coordinates;
  for (const auto& c : spec.coordinates) coordinates.insert(c.name);
  for (pugi::xml_node f : set.child("objects").children()) {
    if (f.type() != pugi::node_element) continue;
    const size_t before = spec.actuators.size();
    readForce(ctx, f);
    // A reserve on a coordinate the model lacks is an error here, naming this file and element
    // (not the model file, as compile() would).
    for (size_t i = before; i < spec.actuators.size(); ++i)
      if (!coordinates.count(spec.actuators[i].coordinate))
        fail(xml, f.child("coordinate"), "coordinate '" + spec.actuators[i].coordinate + "' does not exist in model '" + spec.name + "'");
  }
  checkReferences(ctx);
}

}  // namespace myoknee::io
