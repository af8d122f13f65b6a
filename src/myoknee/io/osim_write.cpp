// Writing .osim documents: the model's own XML with some values replaced (osim.h).
#include "myoknee/io/osim.h"
#include "myoknee/io/osim_knee_coupling.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/osim_xml.h"
#include "myoknee/io/text_scan.h"

#include <fmt/format.h>
#include <pugixml.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string_view>

namespace myoknee::io {
namespace {

/// Loads `inputOsim` (comments kept) and returns its <OpenSimDocument>.
pugi::xml_node loadOsimDocument(const std::string& inputOsim, pugi::xml_document& doc) {
  detail::parseXml(inputOsim, text::readFile(inputOsim), doc, pugi::parse_default | pugi::parse_comments | pugi::parse_declaration);
  const pugi::xml_node root = doc.child("OpenSimDocument");
  if (!root) throw InputError(inputMessage(inputOsim, "", "an <OpenSimDocument> root element"));
  return root;
}

/// The mesh files the model names (Mesh and Smith2018ContactMesh <mesh_file>, <mesh_back_file>;
/// OpenSim 3's <geometry_file> and <geometry_files>) rewritten so that they resolve from the folder
/// the model is written to, as OpenSim looks them up (beside the model, then in its Geometry
/// folder; detail::findMesh): a file found from the input model's folder that the same text does
/// not find from the output's folder is written as its path relative to the output's folder. A mesh
/// not found from the input is left as written (the reader warns of it, as it did for the input).
/// `outputPath` may be the staged name (io/output_set.h): the folder is the final file's.
void relocateMeshFiles(const std::string& inputOsim, pugi::xml_node root, const std::string& outputPath) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path from = fs::absolute(fs::path(inputOsim), ec).parent_path().lexically_normal();
  const fs::path to = fs::absolute(fs::path(finalName(outputPath)), ec).parent_path().lexically_normal();
  if (from == to) return;
  const auto relocated = [&](const std::string& file) {
    const std::string found = detail::findMesh(from, file);
    if (found.empty() || detail::findMesh(to, file) == found) return file;
    const fs::path absolute = fs::absolute(fs::path(found), ec).lexically_normal();
    const fs::path relative = absolute.lexically_relative(to);
    return relative.empty() ? absolute.generic_string() : relative.generic_string();
  };
  const std::function<void(pugi::xml_node)> visit = [&](pugi::xml_node n) {
    for (pugi::xml_node c : n.children()) {
      if (c.type() != pugi::node_element) continue;
      const std::string_view name = c.name();
      if (name == "mesh_file" || name == "mesh_back_file" || name == "geometry_file") {
        const std::string file(text::trim(c.text().as_string()));
        if (!file.empty()) c.text().set(relocated(file).c_str());
      } else if (name == "geometry_files") {
        std::string words, w;
        std::istringstream in(c.text().as_string());
        while (in >> w) words += (words.empty() ? "" : " ") + relocated(w);
        c.text().set(words.c_str());
      } else {
        visit(c);
      }
    }
  };
  visit(root);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec3(const model::Vec3& v) { return " " + number(v[0]) + " " + number(v[1]) + " " + number(v[2]); }

/// The element with that name attribute whose element name passes `type` (first in document order).
template <class TypeTest>
pugi::xml_node findNamed(pugi::xml_node root, const std::string& name, TypeTest type) {
  return root.find_node([&](pugi::xml_node n) { return n.type() == pugi::node_element && name == n.attribute("name").value() && type(n.name()); });
}

bool endsWith(std::string_view s, std::string_view tail) { return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail; }

/// Sets the text of child `element` of `node`; the child must exist.
void setChild(const std::string& file, pugi::xml_node node, const char* element, const std::string& value, const std::string& what) {
  pugi::xml_node e = node.child(element);
  if (!e) throw InputError(inputMessage(file, what, std::string("a <") + element + "> element"));
  e.text().set(value.c_str());
}

/// Sets child `element` when the document has it (optional sizes of wrap objects).
void setIfPresent(pugi::xml_node node, const char* element, const std::string& value) {
  if (pugi::xml_node e = node.child(element)) e.text().set(value.c_str());
}

/// A Function element of a spec function (Constant, Linear, SimmSpline and Multiplier are written
/// only as the Multiplier around the document's own function; see writeTranslationFunction).
void writeTranslationFunction(const std::string& file, pugi::xml_node axisNode, const model::FunctionSpec& f, bool v4,
                              const std::string& what) {
  if (f.kind != model::FunctionSpec::Kind::Multiplier) return;  // unchanged
  pugi::xml_node fn;
  pugi::xml_node holder = axisNode.child("function");  // 3.x: <function><X/></function>
  if (holder) {
    for (pugi::xml_node c : holder.children())
      if (c.type() == pugi::node_element) fn = c;
  } else {
    for (pugi::xml_node c : axisNode.children())
      if (c.type() == pugi::node_element && std::string(c.attribute("name").value()) == "function") fn = c;
  }
  if (!fn) throw InputError(inputMessage(file, what, "a transform function to scale"));
  if (std::string(fn.name()) == "MultiplierFunction") {
    setChild(file, fn, "scale", number(f.scale), what);
    return;
  }
  // Wrap the document's function: <MultiplierFunction><function>X</function><scale>k</scale></MultiplierFunction> (3.x),
  // <MultiplierFunction name="function"><X name="function"/><scale>k</scale></MultiplierFunction> (4.x).
  pugi::xml_node parent = fn.parent();
  pugi::xml_node m = parent.insert_child_before("MultiplierFunction", fn);
  if (v4) {
    m.append_attribute("name") = "function";
    m.append_copy(fn);
  } else {
    m.append_child("function").append_copy(fn);
  }
  m.append_child("scale").text().set(number(f.scale).c_str());
  parent.remove_child(fn);
}


std::string numberList(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += " " + number(x);
  return s;
}

/// Appends `f` to `parent` as OpenSim 4 writes a Function property (the element named by its type,
/// `name` as its name attribute when given; a MultiplierFunction holds its inner function in a
/// <function> element, as OpenSim 4.5 writes it).
void appendFunction(const std::string& file, pugi::xml_node parent, const model::FunctionSpec& f, const char* name,
                    const std::string& what) {
  using Kind = model::FunctionSpec::Kind;
  const char* tag = nullptr;
  switch (f.kind) {
    case Kind::Constant: tag = "Constant"; break;
    case Kind::Linear: tag = "LinearFunction"; break;
    case Kind::SimmSpline: tag = "SimmSpline"; break;
    case Kind::PiecewiseLinear: tag = "PiecewiseLinearFunction"; break;
    case Kind::Polynomial: tag = "PolynomialFunction"; break;
    case Kind::Multiplier: tag = "MultiplierFunction"; break;
    case Kind::GCVSpline: break;
  }
  if (!tag) throw InputError(inputMessage(file, what, "a function myoknee can write (not a GCVSpline)"));
  pugi::xml_node e = parent.append_child(tag);
  if (name) e.append_attribute("name") = name;
  switch (f.kind) {
    case Kind::Constant: e.append_child("value").text().set(number(f.value).c_str()); break;
    case Kind::Linear:
    case Kind::Polynomial: e.append_child("coefficients").text().set(numberList(f.coefficients).c_str()); break;
    case Kind::SimmSpline:
    case Kind::PiecewiseLinear:
      e.append_child("x").text().set(numberList(f.x).c_str());
      e.append_child("y").text().set(numberList(f.y).c_str());
      break;
    case Kind::Multiplier:
      if (!f.inner) throw InputError(inputMessage(file, what, "a MultiplierFunction with its inner function"));
      appendFunction(file, e.append_child("function"), *f.inner, "function", what);
      e.append_child("scale").text().set(number(f.scale).c_str());
      break;
    case Kind::GCVSpline: break;
  }
}

/// The named child element of `objects` (a set's <objects>), or a null node.
pugi::xml_node namedChild(pugi::xml_node objects, const std::string& name) {
  for (pugi::xml_node n : objects.children())
    if (n.type() == pugi::node_element && name == n.attribute("name").value()) return n;
  return {};
}

/// The socket path of a spec frame name: a body name is /bodyset/<name>; ground and component
/// paths as they are.
std::string framePath(const std::string& frame) {
  if (frame == "ground") return "/ground";
  if (!frame.empty() && frame[0] == '/') return frame;
  return "/bodyset/" + frame;
}

/// Appends a 4.x <Coordinate> with the spec's default value, range and flags.
void appendCoordinate(pugi::xml_node coordinates, const model::CoordinateSpec& c) {
  pugi::xml_node e = coordinates.append_child("Coordinate");
  e.append_attribute("name") = c.name.c_str();
  e.append_child("default_value").text().set(number(c.defaultValue).c_str());
  e.append_child("default_speed_value").text().set(number(c.defaultSpeed).c_str());
  e.append_child("range").text().set((number(c.rangeMin) + " " + number(c.rangeMax)).c_str());
  e.append_child("clamped").text().set(c.clamped ? "true" : "false");
  e.append_child("locked").text().set(c.locked ? "true" : "false");
  e.append_child("prescribed").text().set("false");
}

/// Appends a 4.x CoordinateCouplerConstraint with one independent coordinate.
void appendCoupler(const std::string& file, pugi::xml_node objects, const model::CouplerConstraintSpec& k) {
  pugi::xml_node e = objects.append_child("CoordinateCouplerConstraint");
  e.append_attribute("name") = k.name.c_str();
  e.append_child("isEnforced").text().set(k.enabled ? "true" : "false");
  appendFunction(file, e.append_child("coupled_coordinates_function"), k.function, nullptr, "constraint " + k.name);
  std::string independent;
  for (const auto& c : k.independentCoordinates) independent += (independent.empty() ? "" : " ") + c;
  e.append_child("independent_coordinate_names").text().set(independent.c_str());
  e.append_child("dependent_coordinate_name").text().set(k.dependentCoordinate.c_str());
  e.append_child("scale_factor").text().set(number(k.scaleFactor).c_str());
}

/// Appends the extension's path points and wraps to a muscle's <GeometryPath>; the wraps that
/// spanned the whole path (range absent or -1 -1) are kept on the original points.
void extendPath(const std::string& file, pugi::xml_node muscle, const OsimKneeCoupling::PathExtension& x) {
  const std::string what = "muscle " + x.muscle;
  pugi::xml_node gp = muscle.child("GeometryPath");
  pugi::xml_node points = gp.child("PathPointSet").child("objects");
  if (!gp || !points) throw InputError(inputMessage(file, what, "a <GeometryPath> with a <PathPointSet>"));
  int n = 0;
  for (pugi::xml_node p : points.children()) n += p.type() == pugi::node_element ? 1 : 0;
  if (n != x.originalPoints)
    throw InputError(inputMessage(file, what, fmt::format("{} path points, as in the model read (found {})", x.originalPoints, n)));
  for (const model::PathPointSpec& p : x.points) {
    pugi::xml_node e = points.append_child("PathPoint");
    e.append_attribute("name") = p.name.c_str();
    e.append_child("socket_parent_frame").text().set(framePath(p.frame).c_str());
    e.append_child("location").text().set(vec3(p.location).c_str());
  }
  pugi::xml_node wrapSet = gp.child("PathWrapSet");
  if (!wrapSet) wrapSet = gp.insert_child_after("PathWrapSet", gp.child("PathPointSet"));
  pugi::xml_node wraps = wrapSet.child("objects");
  if (!wraps) wraps = wrapSet.prepend_child("objects");
  for (pugi::xml_node w : wraps.children("PathWrap")) {
    pugi::xml_node r = w.child("range");
    const std::string range = r ? detail::text(r) : std::string();
    if (!r) r = w.append_child("range");
    if (range.empty() || range == "-1 -1") r.text().set(fmt::format("1 {}", x.originalPoints).c_str());
  }
  for (const model::PathWrapSpec& w : x.wraps) {
    pugi::xml_node e = wraps.append_child("PathWrap");
    e.append_attribute("name") = ("patellar_tendon_" + w.wrapObject).c_str();
    e.append_child("wrap_object").text().set(w.wrapObject.c_str());
    e.append_child("method").text().set(w.method.c_str());
    e.append_child("range").text().set(fmt::format("{} {}", w.rangeBegin, w.rangeEnd).c_str());
  }
  setChild(file, muscle, "tendon_slack_length", number(x.tendonSlackLength), what);
}

/// The TransformAxis `index` of `joint` given `coordinate` (empty: none) and `f`.
void setTransformAxis(const std::string& file, pugi::xml_node joint, int index, const std::string& coordinate,
                      const model::FunctionSpec& f, const std::string& what) {
  static const char* names[6] = {"rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"};
  pugi::xml_node axis = namedChild(joint.child("SpatialTransform"), names[index]);
  if (!axis) throw InputError(inputMessage(file, what, std::string("a TransformAxis ") + names[index]));
  pugi::xml_node coordinates = axis.child("coordinates");
  if (!coordinates) coordinates = axis.prepend_child("coordinates");
  coordinates.text().set(coordinate.c_str());
  std::vector<pugi::xml_node> old;
  for (pugi::xml_node c : axis.children())
    if (c.type() == pugi::node_element && std::string(c.attribute("name").value()) == "function") old.push_back(c);
  for (pugi::xml_node c : old) axis.remove_child(c);
  appendFunction(file, axis, f, "function", what + " " + names[index]);
}

}  // namespace

void writeOsimWithMuscleValues(const std::string& inputOsim, const std::vector<OsimMuscleValues>& muscles,
                               const std::string& note, const std::string& outputPath) {
  pugi::xml_document doc;
  const pugi::xml_node root = loadOsimDocument(inputOsim, doc);
  for (const auto& m : muscles) {
    const pugi::xml_node node = root.find_node([&](pugi::xml_node n) {
      return n.type() == pugi::node_element && m.name == n.attribute("name").value() && n.child("max_isometric_force");
    });
    if (!node) throw InputError(inputMessage(inputOsim, "ForceSet", "a muscle named '" + m.name + "' with <max_isometric_force>"));
    const std::pair<const char*, double> values[] = {{"max_isometric_force", m.maxIsometricForce},
                                                     {"optimal_fiber_length", m.optimalFiberLength},
                                                     {"tendon_slack_length", m.tendonSlackLength}};
    for (const auto& [element, v] : values) setChild(inputOsim, node, element, number(v), "muscle " + m.name);
  }
  relocateMeshFiles(inputOsim, root, outputPath);
  detail::saveXml(doc, root, outputPath, "\t", note);
}

void writeScaledOsim(const std::string& inputOsim, const model::ModelSpec& scaled, const std::string& note,
                     const std::string& outputPath) {
  pugi::xml_document doc;
  const pugi::xml_node root = loadOsimDocument(inputOsim, doc);
  const bool v4 = root.attribute("Version").as_int() >= 40000;
  const pugi::xml_node modelNode = root.child("Model");
  const auto any = [](const char*) { return true; };
  const auto isJoint = [](const char* n) { return endsWith(n, "Joint"); };
  const auto require = [&](pugi::xml_node n, const std::string& what) {
    if (!n) throw InputError(inputMessage(inputOsim, what, "the element of the scaled model in the document"));
    return n;
  };

  // Bodies.
  for (const auto& b : scaled.bodies) {
    const std::string what = "body " + b.name;
    const pugi::xml_node n = require(findNamed(modelNode, b.name, [](const char* t) { return std::string(t) == "Body"; }), what);
    setChild(inputOsim, n, "mass", number(b.mass), what);
    setChild(inputOsim, n, "mass_center", vec3(b.massCenter), what);
    if (n.child("inertia")) {
      std::string v;
      for (double x : b.inertia) v += " " + number(x);
      setChild(inputOsim, n, "inertia", v, what);
    } else {
      const char* names[6] = {"inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_xz", "inertia_yz"};
      for (int i = 0; i < 6; ++i) setChild(inputOsim, n, names[i], number(b.inertia[static_cast<size_t>(i)]), what);
    }
  }
  // Frames: 3.x joint frames are the joint's location_in_parent / location; 4.x PhysicalOffsetFrames
  // are found by their name under their owner (the joint or body named by the path's second-last part).
  for (const auto& f : scaled.frames) {
    const std::string what = "frame " + f.name;
    const auto slash = f.name.rfind('/');
    const std::string last = f.name.substr(slash + 1);
    const std::string ownerPath = f.name.substr(0, slash == std::string::npos ? 0 : slash);
    const std::string owner = ownerPath.substr(ownerPath.rfind('/') + 1);
    const pugi::xml_node frame = modelNode.find_node([&](pugi::xml_node n) {
      if (std::string(n.name()) != "PhysicalOffsetFrame" || last != n.attribute("name").value()) return false;
      pugi::xml_node o = n.parent();
      while (o && !o.attribute("name")) o = o.parent();
      return o && owner == o.attribute("name").value();
    });
    if (frame) {
      setChild(inputOsim, frame, "translation", vec3(f.translation), what);
      continue;
    }
    const pugi::xml_node joint = require(findNamed(modelNode, owner, isJoint), what);
    // The 3.x joint's parent-side frame hangs on its parent_body; the child-side one on the child.
    const bool inParent = f.parent == detail::text(joint.child("parent_body"));
    setChild(inputOsim, joint, inParent ? "location_in_parent" : "location", vec3(f.translation), what);
  }
  // CustomJoint translation functions.
  for (const auto& j : scaled.joints) {
    if (j.type != model::JointType::Custom) continue;
    const std::string what = "joint " + j.name;
    const pugi::xml_node joint = require(findNamed(modelNode, j.name, isJoint), what);
    const char* axisNames[3] = {"translation1", "translation2", "translation3"};
    for (int a = 0; a < 3; ++a) {
      const pugi::xml_node axis = require(findNamed(joint, axisNames[a], [](const char* t) { return std::string(t) == "TransformAxis"; }),
                                          what + " " + axisNames[a]);
      writeTranslationFunction(inputOsim, axis, j.axes[static_cast<size_t>(3 + a)].function, v4, what + " " + axisNames[a]);
    }
  }
  // Markers: locations; those not in the scaled model are removed.
  if (pugi::xml_node set = modelNode.child("MarkerSet").child("objects")) {
    for (pugi::xml_node n = set.first_child(); n;) {
      const pugi::xml_node next = n.next_sibling();
      if (n.type() == pugi::node_element && std::string(n.name()) == "Marker") {
        const model::MarkerSpec* m = nullptr;
        for (const auto& s : scaled.markers)
          if (s.name == n.attribute("name").value()) m = &s;
        if (m) setChild(inputOsim, n, "location", vec3(m->location), "marker " + m->name);
        else set.remove_child(n);
      }
      n = next;
    }
  }
  // Wrap objects.
  for (const auto& w : scaled.wrapObjects) {
    const std::string what = "wrap object " + w.name;
    const pugi::xml_node n = require(findNamed(modelNode, w.name, [](const char* t) { return std::string_view(t).rfind("Wrap", 0) == 0; }), what);
    setChild(inputOsim, n, "translation", vec3(w.translation), what);
    setIfPresent(n, "radius", number(w.radius));
    setIfPresent(n, "length", number(w.length));
    setIfPresent(n, "dimensions", vec3(w.dimensions));
    setIfPresent(n, "inner_radius", number(w.innerRadius));
    setIfPresent(n, "outer_radius", number(w.outerRadius));
  }
  // Paths: point locations in document order, then the lengths that scale with them.
  const pugi::xml_node forces = modelNode.child("ForceSet");
  const auto writePath = [&](pugi::xml_node owner, const model::PathSpec& path, const std::string& what) {
    const pugi::xml_node points = require(owner.find_node([](pugi::xml_node n) { return std::string(n.name()) == "PathPointSet"; }).child("objects"), what + " PathPointSet");
    size_t i = 0;
    for (pugi::xml_node p : points.children()) {
      if (p.type() != pugi::node_element) continue;
      if (i >= path.points.size() || path.points[i].name != p.attribute("name").value())
        throw InputError(inputMessage(inputOsim, what, "the path points of the scaled model, in order"));
      setChild(inputOsim, p, "location", vec3(path.points[i].location), what + " point " + path.points[i].name);
      ++i;
    }
  };
  for (const auto& m : scaled.muscles) {
    const std::string what = "muscle " + m.name;
    const pugi::xml_node n = require(findNamed(forces, m.name, any), what);
    writePath(n, m.path, what);
    setChild(inputOsim, n, "optimal_fiber_length", number(m.parameters.optimalFibreLength), what);
    setChild(inputOsim, n, "tendon_slack_length", number(m.parameters.tendonSlackLength), what);
  }
  for (const auto& l : scaled.ligaments) {
    const std::string what = "ligament " + l.name;
    const pugi::xml_node n = require(findNamed(forces, l.name, any), what);
    writePath(n, l.path, what);
    setChild(inputOsim, n, "slack_length", number(l.slackLength), what);
  }
  relocateMeshFiles(inputOsim, root, outputPath);
  detail::saveXml(doc, root, outputPath, "\t", note);
}

void writeCoupledKneeOsim(const std::string& inputOsim, const OsimKneeCoupling& k, const std::string& note,
                          const std::string& outputPath) {
  pugi::xml_document doc;
  const pugi::xml_node root = loadOsimDocument(inputOsim, doc);
  if (root.attribute("Version").as_int() < 40000)
    throw InputError(inputMessage(inputOsim, "OpenSimDocument", "an OpenSim 4 document (Version 40000 or later); open and save the "
                                                                "model in OpenSim 4 first"));
  pugi::xml_node modelNode = root.child("Model");
  pugi::xml_node jointSet = modelNode.child("JointSet").child("objects");
  const auto joint = [&](const std::string& name) {
    const pugi::xml_node j = namedChild(jointSet, name);
    if (!j) throw InputError(inputMessage(inputOsim, "JointSet", "a joint named '" + name + "'"));
    return j;
  };

  // Coordinates: the secondary ones removed, the patella's one added.
  for (const std::string& c : k.removedCoordinates) {
    bool found = false;
    for (pugi::xml_node j : jointSet.children()) {
      pugi::xml_node list = j.child("coordinates");
      if (pugi::xml_node e = namedChild(list, c)) list.remove_child(e), found = true;
    }
    if (!found) throw InputError(inputMessage(inputOsim, "JointSet", "a coordinate named '" + c + "'"));
  }
  for (const std::string& c : k.lockedCoordinates) {
    pugi::xml_node e;
    for (pugi::xml_node j : jointSet.children())
      if (!e) e = namedChild(j.child("coordinates"), c);
    if (!e) throw InputError(inputMessage(inputOsim, "JointSet", "a coordinate named '" + c + "'"));
    pugi::xml_node locked = e.child("locked");
    if (!locked) locked = e.append_child("locked");
    locked.text().set("true");
  }
  if (k.patellaCoordinate) {
    pugi::xml_node j = joint(k.patellaJoint);
    pugi::xml_node list = j.child("coordinates");
    if (!list) list = j.prepend_child("coordinates");
    appendCoordinate(list, *k.patellaCoordinate);
  }
  // Transform axes.
  for (const OsimKneeCoupling::Axis& a : k.axes)
    setTransformAxis(inputOsim, joint(a.joint), a.index, a.coordinate, a.function, "joint " + a.joint);
  // The coupler.
  if (k.coupler) {
    pugi::xml_node set = modelNode.child("ConstraintSet");
    if (!set) set = modelNode.insert_child_before("ConstraintSet", modelNode.child("ForceSet"));
    pugi::xml_node objects = set.child("objects");
    if (!objects) objects = set.prepend_child("objects");
    appendCoupler(inputOsim, objects, *k.coupler);
  }
  // Forces and contact meshes.
  pugi::xml_node forces = modelNode.child("ForceSet").child("objects");
  for (const std::string& f : k.removedForces) {
    const pugi::xml_node e = namedChild(forces, f);
    if (!e) throw InputError(inputMessage(inputOsim, "ForceSet", "a force named '" + f + "'"));
    forces.remove_child(e);
  }
  for (const std::string& m : k.removedContactMeshes) {
    const pugi::xml_node e = modelNode.find_node([&](pugi::xml_node n) {
      return n.type() == pugi::node_element && std::string(n.name()) == "Smith2018ContactMesh" && m == n.attribute("name").value();
    });
    if (!e) throw InputError(inputMessage(inputOsim, "Model", "a Smith2018ContactMesh named '" + m + "'"));
    e.parent().remove_child(e);
  }
  // Paths continued along the patellar tendon.
  for (const OsimKneeCoupling::PathExtension& x : k.extensions) {
    const pugi::xml_node m = namedChild(forces, x.muscle);
    if (!m) throw InputError(inputMessage(inputOsim, "ForceSet", "a muscle named '" + x.muscle + "'"));
    extendPath(inputOsim, m, x);
  }
  relocateMeshFiles(inputOsim, root, outputPath);
  detail::saveXml(doc, root, outputPath, "\t", note);
}

std::vector<std::string> writeForceSetWithoutCoordinates(const std::string& inputXml, const std::vector<std::string>& coordinates,
                                                         const std::string& note, const std::string& outputPath) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(inputXml.c_str(), pugi::parse_default | pugi::parse_comments | pugi::parse_declaration);
  if (!parsed) throw InputError(inputMessage(inputXml, "", std::string("a readable XML document (") + parsed.description() + ")"));
  pugi::xml_node root = doc.document_element();
  const pugi::xml_node set = std::string(root.name()) == "ForceSet" ? root : root.child("ForceSet");
  if (!set) throw InputError(inputMessage(inputXml, root.name(), "a <ForceSet>"));
  std::vector<std::string> removed;
  pugi::xml_node objects = set.child("objects");
  for (pugi::xml_node n = objects.first_child(); n;) {
    const pugi::xml_node next = n.next_sibling();
    if (n.type() == pugi::node_element && std::string(n.name()) == "CoordinateActuator" &&
        std::find(coordinates.begin(), coordinates.end(), detail::text(n.child("coordinate"))) != coordinates.end()) {
      removed.push_back(n.attribute("name").value());
      objects.remove_child(n);
    }
    n = next;
  }
  detail::saveXml(doc, root, outputPath, "\t", note);
  return removed;
}

void writeOsimMarkerSet(const std::string& osimPath, const std::string& outputPath) {
  pugi::xml_document doc;
  const pugi::xml_node root = loadOsimDocument(osimPath, doc);
  const pugi::xml_node set = root.child("Model").child("MarkerSet");
  if (!set) throw InputError(inputMessage(osimPath, "Model", "a <MarkerSet>"));
  pugi::xml_document out;
  pugi::xml_node decl = out.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  pugi::xml_node outRoot = out.append_child("OpenSimDocument");
  outRoot.append_attribute("Version") = root.attribute("Version").value();
  outRoot.append_copy(set);
  detail::saveXml(out, outRoot, outputPath, "\t");
}

}  // namespace myoknee::io
