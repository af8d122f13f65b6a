// An OpenSim 3.x model document rewritten in OpenSim 4's layout (Version 40000), element by
// element as OpenSim 4 itself reads a 3.x file (osim.h, writeOsimAsOpenSim4): what changes is
// where things are and how they refer to each other, never a value.
//  * ground: the <Body name="ground"> becomes <Ground name="ground"> before the BodySet;
//  * bodies: inertia_xx … inertia_yz → <inertia>xx yy zz xy xz yz</inertia>; <VisibleObject>'s
//    DisplayGeometry → <attached_geometry><Mesh> (scale factors multiplied, socket_frame "..");
//  * joints: each body's <Joint> element moves to <JointSet>, its parent_body/location_in_parent/
//    orientation_in_parent and location/orientation become two PhysicalOffsetFrames
//    "<parent>_offset" and "<child>_offset" (socket_parent /bodyset/<body> or /ground), named by
//    socket_parent_frame / socket_child_frame; its CoordinateSet → <coordinates> (motion_type is
//    derived by OpenSim 4 and dropped);
//  * Function-valued properties: <prop><LinearFunction>…</LinearFunction></prop> →
//    <LinearFunction name="prop">…</LinearFunction> (TransformAxis function, MultiplierFunction's
//    function, prescribed_function, coupled_coordinates_function, x/y/z_location);
//  * isDisabled → isEnforced (constraints) or appliesForce (forces), inverted;
//  * path points and markers: <body>b</body> → <socket_parent_frame>/bodyset/b</...>;
//    ConditionalPathPoint's coordinate and MovingPathPoint's x/y/z_coordinate → sockets with the
//    coordinate's path /jointset/<joint>/<coordinate>;
//  * display-only 3.x elements (VisibleObject, display_preference) are dropped.
#include "myoknee/io/osim.h"

#include "myoknee/error.h"
#include "myoknee/io/osim_xml.h"

#include <pugixml.hpp>

#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace myoknee::io {
namespace detail {

namespace {

std::string textOf(pugi::xml_node n) { return text(n); }

pugi::xml_node firstElement(pugi::xml_node n) {
  for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling())
    if (c.type() == pugi::node_element) return c;
  return {};
}

void setText(pugi::xml_node parent, const char* name, const std::string& value) {
  pugi::xml_node e = parent.child(name);
  if (!e) e = parent.append_child(name);
  e.text().set(value.c_str());
}

// Function properties: <prop><F>…</F></prop> → <F name="prop">…</F>, recursively (Multiplier).
void convertFunctionProperty(pugi::xml_node owner, const char* prop) {
  for (pugi::xml_node holder = owner.child(prop); holder; holder = owner.child(prop)) {
    pugi::xml_node fn = firstElement(holder);
    if (fn) {
      pugi::xml_node moved = owner.insert_copy_before(fn, holder);
      moved.remove_attribute("name");
      moved.prepend_attribute("name") = prop;
      convertFunctionProperty(moved, "function");
    }
    owner.remove_child(holder);
  }
}

// isDisabled → `replacement` (its negation).
void convertDisabled(pugi::xml_node n, const char* replacement) {
  if (pugi::xml_node d = n.child("isDisabled")) {
    const std::string v = textOf(d);
    const bool disabled = v == "true" || v == "1";
    pugi::xml_node e = n.insert_child_before(replacement, d);
    e.text().set(disabled ? "false" : "true");
    n.remove_child(d);
  }
}

std::string framePath(const std::string& body) { return body == "ground" ? "/ground" : "/bodyset/" + body; }

// <body>b</body> → <socket_parent_frame>/bodyset/b</socket_parent_frame>.
void convertBodyReference(pugi::xml_node n) {
  if (pugi::xml_node b = n.child("body")) {
    pugi::xml_node s = n.insert_child_before("socket_parent_frame", b);
    s.text().set(framePath(textOf(b)).c_str());
    n.remove_child(b);
  }
}

void removeAll(pugi::xml_node n, const char* name) {
  while (pugi::xml_node c = n.child(name)) n.remove_child(c);
}

// DisplayGeometry of a 3.x VisibleObject → 4.x Mesh elements in <attached_geometry>.
void convertVisibleObject(pugi::xml_node owner, const std::string& ownerName) {
  pugi::xml_node vis = owner.child("VisibleObject");
  if (!vis) return;
  std::vector<double> scale{1, 1, 1};
  std::istringstream(textOf(vis.child("scale_factors"))) >> scale[0] >> scale[1] >> scale[2];
  pugi::xml_node attached;
  int k = 0;
  for (pugi::xml_node g : vis.child("GeometrySet").child("objects").children("DisplayGeometry")) {
    const std::string file = textOf(g.child("geometry_file"));
    if (file.empty()) continue;
    if (!attached) attached = owner.insert_child_after("attached_geometry", vis);
    std::vector<double> s{1, 1, 1};
    std::istringstream(textOf(g.child("scale_factors"))) >> s[0] >> s[1] >> s[2];
    pugi::xml_node mesh = attached.append_child("Mesh");
    mesh.append_attribute("name") = (ownerName + "_geom_" + std::to_string(++k)).c_str();
    setText(mesh, "socket_frame", "..");
    std::ostringstream sf;
    sf.precision(17);
    sf << scale[0] * s[0] << " " << scale[1] * s[1] << " " << scale[2] * s[2];
    setText(mesh, "scale_factors", sf.str());
    setText(mesh, "mesh_file", file);
  }
  owner.remove_child(vis);
}

void convertWrapObjects(pugi::xml_node set) {
  for (pugi::xml_node w : set.child("objects").children()) {
    if (w.type() != pugi::node_element) continue;
    removeAll(w, "VisibleObject");
    removeAll(w, "display_preference");
  }
}

// The coordinates of a 3.x joint (CoordinateSet) as a 4.x <coordinates> list.
void convertCoordinates(pugi::xml_node joint, pugi::xml_node out, std::map<std::string, std::string>& coordinateJoint) {
  pugi::xml_node list = out.append_child("coordinates");
  for (pugi::xml_node c : joint.child("CoordinateSet").child("objects").children("Coordinate")) {
    pugi::xml_node n = list.append_copy(c);
    removeAll(n, "motion_type");
    convertFunctionProperty(n, "prescribed_function");
    coordinateJoint[nameOf(c)] = nameOf(joint);
  }
}

pugi::xml_node offsetFrame(pugi::xml_node frames, const std::string& name, const std::string& body, const std::string& translation,
                           const std::string& orientation) {
  pugi::xml_node f = frames.append_child("PhysicalOffsetFrame");
  f.append_attribute("name") = name.c_str();
  setText(f, "socket_parent", framePath(body));
  setText(f, "translation", translation.empty() ? "0 0 0" : translation);
  setText(f, "orientation", orientation.empty() ? "0 0 0" : orientation);
  return f;
}

// A 3.x joint of body `child` as a 4.x joint element appended to `jointSet`.
void convertJoint(const std::string& file, pugi::xml_node joint, const std::string& child, pugi::xml_node jointSet,
                  std::map<std::string, std::string>& coordinateJoint) {
  const std::string parent = textOf(joint.child("parent_body"));
  if (parent.empty()) throw InputError(inputMessage(file, "joint " + nameOf(joint), "a <parent_body>"));
  pugi::xml_node out = jointSet.append_child(joint.name());
  out.append_attribute("name") = nameOf(joint).c_str();
  const std::string parentFrame = parent + "_offset", childFrame = child + "_offset";
  setText(out, "socket_parent_frame", parentFrame);
  setText(out, "socket_child_frame", childFrame);
  convertCoordinates(joint, out, coordinateJoint);
  pugi::xml_node frames = out.append_child("frames");
  offsetFrame(frames, parentFrame, parent, textOf(joint.child("location_in_parent")), textOf(joint.child("orientation_in_parent")));
  offsetFrame(frames, childFrame, child, textOf(joint.child("location")), textOf(joint.child("orientation")));
  if (pugi::xml_node st = joint.child("SpatialTransform")) {
    pugi::xml_node s = out.append_copy(st);
    for (pugi::xml_node ax : s.children("TransformAxis")) convertFunctionProperty(ax, "function");
  }
}

// Ground, bodies (inertia, display) and joints.
void convertBodies(const std::string& file, pugi::xml_node model, std::map<std::string, std::string>& coordinateJoint) {
  pugi::xml_node bodySet = model.child("BodySet");
  if (!bodySet) throw InputError(inputMessage(file, "Model", "a <BodySet>"));
  pugi::xml_node jointSet = model.insert_child_after("JointSet", bodySet);
  jointSet.append_attribute("name") = "jointset";
  pugi::xml_node joints = jointSet.append_child("objects");
  pugi::xml_node objects = bodySet.child("objects");
  for (pugi::xml_node body = objects.first_child(); body;) {
    pugi::xml_node next = body.next_sibling();
    if (body.type() != pugi::node_element) {
      body = next;
      continue;
    }
    const std::string name = nameOf(body);
    convertVisibleObject(body, name);
    if (pugi::xml_node w = body.child("WrapObjectSet")) convertWrapObjects(w);
    if (name == "ground") {
      pugi::xml_node ground = model.insert_child_before("Ground", bodySet);
      ground.append_attribute("name") = "ground";
      if (pugi::xml_node g = body.child("attached_geometry")) ground.append_copy(g);
      if (pugi::xml_node w = body.child("WrapObjectSet")) ground.append_copy(w);
      objects.remove_child(body);
      body = next;
      continue;
    }
    if (body.child("inertia_xx")) {
      const char* names[6] = {"inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_xz", "inertia_yz"};
      std::string v;
      for (const char* n : names) v += (v.empty() ? "" : " ") + textOf(body.child(n));
      pugi::xml_node in = body.insert_child_before("inertia", body.child("inertia_xx"));
      in.text().set(v.c_str());
      for (const char* n : names) body.remove_child(n);
    }
    if (pugi::xml_node j = body.child("Joint")) {
      if (pugi::xml_node joint = firstElement(j)) convertJoint(file, joint, name, joints, coordinateJoint);
      body.remove_child(j);
    }
    body = next;
  }
  bodySet.remove_attribute("name");
  bodySet.prepend_attribute("name") = "bodyset";
}

std::string coordinatePath(const std::map<std::string, std::string>& coordinateJoint, const std::string& c) {
  const auto it = coordinateJoint.find(c);
  return it == coordinateJoint.end() ? c : "/jointset/" + it->second + "/" + c;
}

// Sockets of the path points of a GeometryPath.
void convertPath(pugi::xml_node path, const std::map<std::string, std::string>& coordinateJoint) {
  removeAll(path, "VisibleObject");
  for (pugi::xml_node p : path.child("PathPointSet").child("objects").children()) {
    if (p.type() != pugi::node_element) continue;
    convertBodyReference(p);
    if (std::strcmp(p.name(), "ConditionalPathPoint") == 0)
      if (pugi::xml_node c = p.child("coordinate")) {
        p.insert_child_before("socket_coordinate", c).text().set(coordinatePath(coordinateJoint, textOf(c)).c_str());
        p.remove_child(c);
      }
    if (std::strcmp(p.name(), "MovingPathPoint") == 0)
      for (const char* axis : {"x", "y", "z"}) {
        const std::string loc = std::string(axis) + "_location", coord = std::string(axis) + "_coordinate";
        convertFunctionProperty(p, loc.c_str());
        if (pugi::xml_node c = p.child(coord.c_str())) {
          p.insert_child_before(("socket_" + coord).c_str(), c).text().set(coordinatePath(coordinateJoint, textOf(c)).c_str());
          p.remove_child(c);
        }
      }
  }
}

}  // namespace

void convertToOpenSim4(const std::string& file, pugi::xml_node root) {
  if (root.attribute("Version").as_int() >= 40000) return;
  root.attribute("Version").set_value("40000");
  pugi::xml_node model = root.child("Model");
  std::map<std::string, std::string> coordinateJoint;
  convertBodies(file, model, coordinateJoint);
  for (pugi::xml_node c : model.child("ConstraintSet").child("objects").children()) {
    if (c.type() != pugi::node_element) continue;
    convertDisabled(c, "isEnforced");
    convertFunctionProperty(c, "coupled_coordinates_function");
  }
  for (pugi::xml_node f : model.child("ForceSet").child("objects").children()) {
    if (f.type() != pugi::node_element) continue;
    convertDisabled(f, "appliesForce");
    if (pugi::xml_node gp = f.child("GeometryPath")) convertPath(gp, coordinateJoint);
  }
  for (pugi::xml_node m : model.child("MarkerSet").child("objects").children("Marker")) {
    convertBodyReference(m);
    removeAll(m, "VisibleObject");
  }
  for (pugi::xml_node g : model.child("ContactGeometrySet").child("objects").children()) {
    if (pugi::xml_node b = g.child("body_name")) {
      g.insert_child_before("socket_frame", b).text().set(framePath(textOf(b)).c_str());
      g.remove_child(b);
    }
    removeAll(g, "VisibleObject");
    removeAll(g, "display_preference");
  }
  const std::pair<const char*, const char*> sets[] = {{"ConstraintSet", "constraintset"}, {"ForceSet", "forceset"},
                                                      {"MarkerSet", "markerset"},         {"ContactGeometrySet", "contactgeometryset"},
                                                      {"ControllerSet", "controllerset"}, {"ProbeSet", "probeset"},
                                                      {"ComponentSet", "componentset"}};
  for (const auto& [element, name] : sets)
    if (pugi::xml_node s = model.child(element)) {
      s.remove_attribute("name");
      s.prepend_attribute("name") = name;
    }
}

}  // namespace detail

void writeOsimAsOpenSim4(const std::string& inputOsim, const std::string& note, const std::string& outputPath) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(inputOsim.c_str(), pugi::parse_default | pugi::parse_comments | pugi::parse_declaration);
  if (!parsed) throw InputError(inputMessage(inputOsim, "", std::string("a readable .osim document (") + parsed.description() + ")"));
  pugi::xml_node root = doc.child("OpenSimDocument");
  if (!root || !root.child("Model")) throw InputError(inputMessage(inputOsim, "", "an <OpenSimDocument> with a <Model>"));
  detail::convertToOpenSim4(inputOsim, root);
  detail::saveXml(doc, root, outputPath, "\t", note);
}

}  // namespace myoknee::io
