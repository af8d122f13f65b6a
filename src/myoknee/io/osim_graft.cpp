// Writing a grafted knee into the target's own XML (osim_graft.h), in the style of osim_write.cpp:
// the target's document, edited; the template's elements copied and overwritten.
#include "myoknee/io/osim_graft.h"

#include "myoknee/error.h"
#include "myoknee/io/osim_xml.h"

#include <pugixml.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string_view>

namespace myoknee::io {
namespace {

using detail::nameOf;
using model::GraftedElement;

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec3(const model::Vec3& v) { return number(v[0]) + " " + number(v[1]) + " " + number(v[2]); }

pugi::xml_node loadDocument(const std::string& file, pugi::xml_document& doc) {
  const pugi::xml_parse_result parsed = doc.load_file(file.c_str(), pugi::parse_default | pugi::parse_comments | pugi::parse_declaration);
  if (!parsed) throw InputError(inputMessage(file, "", std::string("a readable .osim document (") + parsed.description() + ")"));
  pugi::xml_node root = doc.child("OpenSimDocument");
  if (!root || !root.child("Model")) throw InputError(inputMessage(file, "", "an <OpenSimDocument> with a <Model>"));
  return root;
}

// Sets (or adds) child `name` of `n` to `value`.
void set(pugi::xml_node n, const char* name, const std::string& value) {
  pugi::xml_node e = n.child(name);
  if (!e) e = n.append_child(name);
  e.text().set(value.c_str());
}

void setIfPresent(pugi::xml_node n, const char* name, const std::string& value) {
  if (pugi::xml_node e = n.child(name)) e.text().set(value.c_str());
}

void rename(pugi::xml_node n, const std::string& name) {
  n.remove_attribute("name");
  n.prepend_attribute("name") = name.c_str();
}

// The first element below `scope` of element name `type` ("" = any) named `name`.
pugi::xml_node findNamed(pugi::xml_node scope, const char* type, const std::string& name) {
  return scope.find_node([&](pugi::xml_node n) {
    return n.type() == pugi::node_element && name == n.attribute("name").value() && (!*type || std::strcmp(n.name(), type) == 0);
  });
}

// <Set><objects/> of the model, made when missing.
pugi::xml_node objectsOf(pugi::xml_node model, const char* set, const char* setName) {
  pugi::xml_node s = model.child(set);
  if (!s) {
    s = model.append_child(set);
    s.append_attribute("name") = setName;
  }
  pugi::xml_node o = s.child("objects");
  return o ? o : s.append_child("objects");
}

std::string framePath(const std::string& frame) {
  if (frame == "ground") return "/ground";
  return frame.rfind('/', 0) == 0 ? frame : "/bodyset/" + frame;
}

std::string lastPart(const std::string& path) { return path.substr(path.rfind('/') + 1); }

// A spec frame's element: "/bodyset/<b>/…/<f>" → the PhysicalOffsetFrame <f> inside body <b>;
// "/jointset/<j>/<f>" → inside joint <j>.
pugi::xml_node findFrame(pugi::xml_node model, const std::string& specName) {
  const auto second = specName.find('/', 1);
  const auto third = specName.find('/', second + 1);
  if (second == std::string::npos || third == std::string::npos) return {};
  const std::string owner = specName.substr(second + 1, third - second - 1);
  const bool joint = specName.rfind("/jointset/", 0) == 0;
  pugi::xml_node o = joint ? findNamed(model.child("JointSet"), "", owner) : findNamed(model.child("BodySet"), "Body", owner);
  return o ? findNamed(o, "PhysicalOffsetFrame", lastPart(specName)) : pugi::xml_node();
}

template <class T>
const T& specNamed(const std::vector<T>& list, const std::string& name, const std::string& file, const char* what) {
  const auto it = std::find_if(list.begin(), list.end(), [&](const T& x) { return x.name == name; });
  if (it == list.end()) throw InputError(inputMessage(file, what, "the grafted element '" + name + "'"));
  return *it;
}

// The graft's documents and where things go.
struct Writer {
  const model::KneeGraftSpec& g;
  pugi::xml_node model, templ;
  pugi::xml_node lastJoint;  ///< the grafted joint written last

  pugi::xml_node templateElement(const char* type, const std::string& name) const {
    pugi::xml_node n = findNamed(templ, type, name);
    if (!n) throw InputError(inputMessage(g.templateFile, "", std::string("a <") + (*type ? type : "element") + "> named '" + name + "'"));
    return n;
  }
  pugi::xml_node body(const std::string& name) const {
    pugi::xml_node b = findNamed(model.child("BodySet"), "Body", name);
    if (!b) throw InputError(inputMessage(g.targetFile, "BodySet", "a body '" + name + "'"));
    return b;
  }
  void removeNamed(pugi::xml_node scope, const char* type, const std::string& name) const {
    if (pugi::xml_node n = findNamed(scope, type, name)) n.parent().remove_child(n);
  }
};

// Display meshes of a body or frame: its Mesh elements replaced by `files`.
void setDisplayMeshes(pugi::xml_node owner, const char* list, const std::vector<std::string>& files) {
  if (pugi::xml_node l = owner.child(list)) {
    for (pugi::xml_node m = l.child("Mesh"); m; m = l.child("Mesh")) l.remove_child(m);
  }
  if (files.empty()) return;
  pugi::xml_node l = owner.child(list) ? owner.child(list) : owner.append_child(list);
  int k = 0;
  for (const auto& f : files) {
    pugi::xml_node m = l.append_child("Mesh");
    m.append_attribute("name") = (nameOf(owner) + "_geom_" + std::to_string(++k)).c_str();
    set(m, "socket_frame", "..");
    set(m, "scale_factors", "1 1 1");
    set(m, "mesh_file", f);
  }
}

void removeTargetElements(const Writer& w) {
  const model::KneeGraftSpec& g = w.g;
  for (const auto& j : g.removedJoints)
    if (pugi::xml_node n = findNamed(w.model.child("JointSet"), "", j)) {
      pugi::xml_node marker = n.parent().insert_child_before(pugi::node_comment, n);
      marker.set_value(("replaced by the grafted knee: " + j).c_str());
      n.parent().remove_child(n);
    }
  for (const auto& c : g.removedCouplers) w.removeNamed(w.model.child("ConstraintSet"), "", c);
  for (const auto* list : {&g.removedLigaments, &g.removedSprings, &g.removedContacts})
    for (const auto& name : *list) w.removeNamed(w.model.child("ForceSet"), "", name);
  for (const auto& m : g.removedContactMeshes) w.removeNamed(w.model, "Smith2018ContactMesh", m);
  for (const auto& f : g.removedFrames)
    if (pugi::xml_node n = findFrame(w.model, f)) n.parent().remove_child(n);
  for (const auto& name : g.removedWrapObjects)
    if (pugi::xml_node n = w.model.find_node([&](pugi::xml_node x) {
          return x.type() == pugi::node_element && std::string_view(x.name()).rfind("Wrap", 0) == 0 && name == x.attribute("name").value() &&
                 std::strcmp(x.parent().parent().name(), "WrapObjectSet") == 0;
        }))
      n.parent().remove_child(n);
}

// The template patella body in place of the target's (or after the tibia): mass properties from
// the graft; its frames, wrap objects and display are added as their own elements.
void addBody(Writer& w, const GraftedElement& e) {
  const model::BodySpec& b = specNamed(w.g.model.bodies, e.name, w.g.targetFile, "BodySet");
  pugi::xml_node objects = w.model.child("BodySet").child("objects");
  pugi::xml_node at = w.g.replacedBody.empty() ? pugi::xml_node() : findNamed(objects, "Body", w.g.replacedBody);
  pugi::xml_node n = at ? objects.insert_copy_before(w.templateElement("Body", e.templateName), at)
                        : objects.append_copy(w.templateElement("Body", e.templateName));
  if (at) objects.remove_child(at);
  rename(n, b.name);
  set(n, "mass", number(b.mass));
  set(n, "mass_center", vec3(b.massCenter));
  std::string inertia;
  for (double v : b.inertia) inertia += (inertia.empty() ? "" : " ") + number(v);
  set(n, "inertia", inertia);
  if (pugi::xml_node c = n.child("components")) n.remove_child(c);
  if (pugi::xml_node ws = n.child("WrapObjectSet").child("objects"))
    while (pugi::xml_node x = ws.first_child()) ws.remove_child(x);
  setDisplayMeshes(n, "attached_geometry", b.meshFiles);
}

// A frame on a body: the template's PhysicalOffsetFrame copied into the body's components.
void addBodyFrame(const Writer& w, const GraftedElement& e) {
  const model::FrameSpec& f = specNamed(w.g.model.frames, e.name, w.g.targetFile, "frames");
  pugi::xml_node body = w.body(e.owner);
  pugi::xml_node comps = body.child("components") ? body.child("components") : body.prepend_child("components");
  pugi::xml_node source = findFrame(w.templ, e.templateName);
  pugi::xml_node n = source ? comps.append_copy(source) : comps.append_child("PhysicalOffsetFrame");
  rename(n, lastPart(f.name));
  if (pugi::xml_node c = n.child("components")) n.remove_child(c);
  set(n, "socket_parent", "..");
  set(n, "translation", vec3(f.translation));
  set(n, "orientation", vec3(f.orientation));
  setDisplayMeshes(n, "attached_geometry", f.meshFiles);
}

// A joint: the template's element with the graft's names, frames, coordinates and axes.
void addJoint(Writer& w, const GraftedElement& e) {
  const model::JointSpec& j = specNamed(w.g.model.joints, e.name, w.g.targetFile, "JointSet");
  pugi::xml_node objects = w.model.child("JointSet").child("objects");
  pugi::xml_node source = findNamed(w.templ.child("JointSet"), "", e.templateName);
  if (!source) throw InputError(inputMessage(w.g.templateFile, "JointSet", "a joint named '" + e.templateName + "'"));
  // In place of the target joint it replaces (the comment left there), else after the last one.
  const std::string mark = "replaced by the grafted knee: " + e.replaces;
  pugi::xml_node at = objects.find_child([&](pugi::xml_node x) { return x.type() == pugi::node_comment && mark == x.value(); });
  pugi::xml_node n = at                ? objects.insert_copy_before(source, at)
                     : w.lastJoint     ? objects.insert_copy_after(source, w.lastJoint)
                                       : objects.append_copy(source);
  if (at) objects.remove_child(at);
  w.lastJoint = n;
  rename(n, j.name);
  set(n, "socket_parent_frame", lastPart(j.parentFrame));
  set(n, "socket_child_frame", lastPart(j.childFrame));
  size_t k = 0;
  for (pugi::xml_node c : n.child("coordinates").children("Coordinate")) {
    if (k >= j.coordinates.size()) break;
    const model::CoordinateSpec& cs = specNamed(w.g.model.coordinates, j.coordinates[k++], w.g.targetFile, "coordinates");
    rename(c, cs.name);
    set(c, "default_value", number(cs.defaultValue));
    set(c, "range", number(cs.rangeMin) + " " + number(cs.rangeMax));
    set(c, "clamped", cs.clamped ? "true" : "false");
    set(c, "locked", cs.locked ? "true" : "false");
  }
  pugi::xml_node frames = n.child("frames");
  pugi::xml_node fn[2];
  int i = 0;
  for (pugi::xml_node f : frames.children("PhysicalOffsetFrame"))
    if (i < 2) fn[i++] = f;
  const std::string names[2] = {j.parentFrame, j.childFrame};
  for (int m = 0; m < 2 && fn[m]; ++m) {
    const model::FrameSpec& f = specNamed(w.g.model.frames, names[m], w.g.targetFile, "frames");
    rename(fn[m], lastPart(f.name));
    set(fn[m], "socket_parent", framePath(f.parent));
    set(fn[m], "translation", vec3(f.translation));
    set(fn[m], "orientation", vec3(f.orientation));
  }
  const char* axisNames[6] = {"rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"};
  for (int a = 0; a < 6; ++a) {
    pugi::xml_node ax = findNamed(n.child("SpatialTransform"), "TransformAxis", axisNames[a]);
    if (!ax) continue;
    std::string coords;
    for (const auto& c : j.axes[static_cast<size_t>(a)].coordinates) coords += (coords.empty() ? "" : " ") + c;
    set(ax, "coordinates", coords);
    set(ax, "axis", vec3(j.axes[static_cast<size_t>(a)].axis));
  }
}

void addWrapObject(const Writer& w, const GraftedElement& e) {
  const model::WrapObjectSpec& s = specNamed(w.g.model.wrapObjects, e.name, w.g.targetFile, "wrap objects");
  pugi::xml_node body = w.body(e.owner);
  pugi::xml_node set_ = body.child("WrapObjectSet");
  if (!set_) {
    set_ = body.append_child("WrapObjectSet");
    set_.append_attribute("name") = "wrapobjectset";
  }
  pugi::xml_node objects = set_.child("objects") ? set_.child("objects") : set_.append_child("objects");
  pugi::xml_node source = w.templ.find_node([&](pugi::xml_node x) {
    return x.type() == pugi::node_element && std::string_view(x.name()).rfind("Wrap", 0) == 0 && e.templateName == x.attribute("name").value();
  });
  if (!source) throw InputError(inputMessage(w.g.templateFile, "", "a wrap object named '" + e.templateName + "'"));
  pugi::xml_node n = objects.append_copy(source);
  rename(n, s.name);
  set(n, "translation", vec3(s.translation));
  set(n, "xyz_body_rotation", vec3(s.xyzBodyRotation));
  set(n, "quadrant", s.quadrant);
  setIfPresent(n, "dimensions", vec3(s.dimensions));
  setIfPresent(n, "radius", number(s.radius));
  setIfPresent(n, "length", number(s.length));
  setIfPresent(n, "inner_radius", number(s.innerRadius));
  setIfPresent(n, "outer_radius", number(s.outerRadius));
}

// A path's points and wraps written from the spec (fixed points as new elements; conditional
// and moving points as the element of that name they came from, re-pointed).
void writePath(pugi::xml_node gp, const model::PathSpec& path, pugi::xml_node oldPoints, const std::string& file, const std::string& owner) {
  pugi::xml_node set_ = gp.child("PathPointSet");
  pugi::xml_node objects = set_.child("objects") ? set_.child("objects") : set_.append_child("objects");
  pugi::xml_document keep;
  for (pugi::xml_node p : oldPoints.children()) keep.append_copy(p);
  while (pugi::xml_node c = objects.first_child()) objects.remove_child(c);
  for (const auto& p : path.points) {
    pugi::xml_node n;
    if (p.kind == model::PathPointSpec::Kind::Fixed) {
      n = objects.append_child("PathPoint");
      n.append_attribute("name") = p.name.c_str();
    } else {
      pugi::xml_node old = findNamed(keep, "", p.name);
      if (!old) old = findNamed(keep, "", p.name);
      if (!old) throw InputError(inputMessage(file, owner + " point " + p.name, "the path point element to re-point"));
      n = objects.append_copy(old);
      rename(n, p.name);
    }
    set(n, "socket_parent_frame", framePath(p.frame));
    set(n, "location", vec3(p.location));
  }
  pugi::xml_node wrapSet = gp.child("PathWrapSet") ? gp.child("PathWrapSet") : gp.insert_child_after("PathWrapSet", set_);
  pugi::xml_node wraps = wrapSet.child("objects") ? wrapSet.child("objects") : wrapSet.append_child("objects");
  while (pugi::xml_node c = wraps.first_child()) wraps.remove_child(c);
  int k = 0;
  for (const auto& wr : path.wraps) {
    pugi::xml_node n = wraps.append_child("PathWrap");
    n.append_attribute("name") = ("pathwrap" + (k++ ? "_" + std::to_string(k - 1) : std::string())).c_str();
    set(n, "wrap_object", wr.wrapObject);
    set(n, "method", wr.method);
    set(n, "range", std::to_string(wr.rangeBegin) + " " + std::to_string(wr.rangeEnd));
  }
}

void addLigament(const Writer& w, const GraftedElement& e) {
  const model::LigamentSpec& l = specNamed(w.g.model.ligaments, e.name, w.g.targetFile, "ForceSet");
  pugi::xml_node source = w.templateElement("Blankevoort1991Ligament", e.templateName);
  pugi::xml_node n = objectsOf(w.model, "ForceSet", "forceset").append_copy(source);
  rename(n, l.name);
  pugi::xml_node gp = n.child("GeometryPath");
  if (!gp) throw InputError(inputMessage(w.g.templateFile, "ligament " + e.templateName, "a <GeometryPath>"));
  writePath(gp, l.path, source.child("GeometryPath").child("PathPointSet").child("objects"), w.g.templateFile, "ligament " + e.templateName);
  set(n, "slack_length", number(l.slackLength));
}

void addSpring(const Writer& w, const GraftedElement& e) {
  const model::SpringGeneralizedForceSpec& s = specNamed(w.g.model.springs, e.name, w.g.targetFile, "ForceSet");
  pugi::xml_node n = objectsOf(w.model, "ForceSet", "forceset").append_copy(w.templateElement("SpringGeneralizedForce", e.templateName));
  rename(n, s.name);
  set(n, "coordinate", s.coordinate);
}

void addContactMesh(const Writer& w, const GraftedElement& e) {
  const model::ContactMeshSpec& m = specNamed(w.g.model.contactMeshes, e.name, w.g.targetFile, "ContactGeometrySet");
  pugi::xml_node source = w.templateElement("Smith2018ContactMesh", e.templateName);
  pugi::xml_node n = objectsOf(w.model, "ContactGeometrySet", "contactgeometryset").append_copy(source);
  rename(n, m.name);
  set(n, "socket_frame", framePath(m.frame));
  // The frame scaled with the mesh by OpenSim's ScaleTool: the body the mesh is on.
  if (n.child("socket_scale_frame")) {
    const std::string frame = framePath(m.frame);
    set(n, "socket_scale_frame", frame.substr(0, frame.find('/', std::strlen("/bodyset/"))));
  }
  set(n, "mesh_file", m.meshFile);
  setIfPresent(n, "location", vec3(m.translation));
  setIfPresent(n, "orientation", vec3(m.orientation));
  if (pugi::xml_node s = n.child("scale_factors")) s.text().set("1 1 1");
}

void addContactForce(const Writer& w, const GraftedElement& e) {
  const model::ContactForceSpec& c = specNamed(w.g.model.contacts, e.name, w.g.targetFile, "ForceSet");
  pugi::xml_node n = objectsOf(w.model, "ForceSet", "forceset").append_copy(w.templateElement("Smith2018ArticularContactForce", e.templateName));
  rename(n, c.name);
  set(n, "socket_target_mesh", "/contactgeometryset/" + c.targetMesh);
  set(n, "socket_casting_mesh", "/contactgeometryset/" + c.castingMesh);
}

void updateMuscles(const Writer& w) {
  for (const auto& r : w.g.reattachedMuscles) {
    const model::MuscleSpec& m = specNamed(w.g.model.muscles, r.name, w.g.targetFile, "ForceSet");
    pugi::xml_node n = findNamed(w.model.child("ForceSet"), "", r.name);
    if (!n || !n.child("GeometryPath")) throw InputError(inputMessage(w.g.targetFile, "ForceSet", "a muscle '" + r.name + "' with a <GeometryPath>"));
    pugi::xml_document old;
    old.append_copy(n.child("GeometryPath").child("PathPointSet").child("objects"));
    writePath(n.child("GeometryPath"), m.path, old.first_child(), w.g.targetFile, "muscle " + r.name);
    set(n, "tendon_slack_length", number(m.parameters.tendonSlackLength));
  }
  for (const auto& name : w.g.movedMarkers) {
    const model::MarkerSpec& m = specNamed(w.g.model.markers, name, w.g.targetFile, "MarkerSet");
    pugi::xml_node n = findNamed(w.model.child("MarkerSet"), "Marker", name);
    if (!n) throw InputError(inputMessage(w.g.targetFile, "MarkerSet", "a marker '" + name + "'"));
    set(n, "socket_parent_frame", framePath(m.frame));
    set(n, "location", vec3(m.location));
  }
  for (const auto& [from, to] : w.g.renamedCoordinates)
    for (pugi::xml_node f : w.model.child("ForceSet").child("objects").children("CoordinateActuator"))
      if (detail::childText(f, "coordinate") == from) set(f, "coordinate", to);
}

// Display meshes of the target found where the target lives are referenced from the output's
// folder (a relative path), so that they resolve where the model is written; the graft's own
// meshes (written to <output folder>/Geometry) and meshes not found anyway stay as named.
void relinkDisplayMeshes(const Writer& w, const std::filesystem::path& outDir) {
  namespace fs = std::filesystem;
  const fs::path targetDir = fs::absolute(fs::path(w.g.targetFile)).parent_path();
  const fs::path out = fs::absolute(outDir);
  std::vector<std::string> ours;
  for (const auto& m : w.g.meshFiles) ours.push_back(m.file);
  for (const pugi::xpath_node& x : w.model.select_nodes(".//Mesh/mesh_file")) {
    pugi::xml_node file = x.node();
    const std::string name = detail::text(file);
    if (name.empty() || std::find(ours.begin(), ours.end(), name) != ours.end()) continue;
    const std::string found = detail::findMesh(targetDir, name);
    if (found.empty()) continue;
    file.text().set(fs::relative(fs::absolute(found), out).generic_string().c_str());
  }
}

}  // namespace

void writeGraftedOsim(const model::KneeGraftSpec& g, const std::string& note, const std::string& outputPath,
                      const std::string& modelFolder) {
  pugi::xml_document target, templ;
  pugi::xml_node root = loadDocument(g.targetFile, target);
  const pugi::xml_node templRoot = loadDocument(g.templateFile, templ);
  if (templRoot.attribute("Version").as_int() < 40000)
    throw InputError(inputMessage(g.templateFile, "OpenSimDocument", "an OpenSim 4 document (Version 40000 or later) as the template"));
  detail::convertToOpenSim4(g.targetFile, root);
  Writer w{g, root.child("Model"), templRoot.child("Model"), {}};
  removeTargetElements(w);
  for (const GraftedElement& e : g.added) {
    switch (e.kind) {
      case GraftedElement::Kind::Body: addBody(w, e); break;
      case GraftedElement::Kind::Frame:
        if (e.name.rfind("/jointset/", 0) != 0) addBodyFrame(w, e);
        break;
      case GraftedElement::Kind::Joint: addJoint(w, e); break;
      case GraftedElement::Kind::WrapObject: addWrapObject(w, e); break;
      case GraftedElement::Kind::Ligament: addLigament(w, e); break;
      case GraftedElement::Kind::Spring: addSpring(w, e); break;
      case GraftedElement::Kind::ContactMesh: addContactMesh(w, e); break;
      case GraftedElement::Kind::ContactForce: addContactForce(w, e); break;
    }
  }
  updateMuscles(w);
  relinkDisplayMeshes(w, modelFolder.empty() ? std::filesystem::path(outputPath).parent_path() : std::filesystem::path(modelFolder));
  detail::saveXml(target, root, outputPath, "\t", note);
}

}  // namespace myoknee::io
