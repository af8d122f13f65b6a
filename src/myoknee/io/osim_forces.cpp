// Force elements of an .osim (muscles, ligaments, contact, springs, coordinate actuators) and
// the Smith2018 contact meshes they use.
#include "myoknee/io/mesh.h"
#include "myoknee/io/osim_reader.h"

#include <cstring>

namespace myoknee::io::detail {

namespace {

constexpr const char* kForceTypes =
    "Millard2012EquilibriumMuscle, Thelen2003Muscle, Blankevoort1991Ligament, Smith2018ArticularContactForce, "
    "SpringGeneralizedForce, CoordinateActuator";

// appliesForce (4.x) or the inverse of isDisabled (3.x); true when neither is given.
bool appliesForce(const OsimContext& ctx, pugi::xml_node node) {
  if (node.child("appliesForce")) return childBool(ctx.xml, node, "appliesForce", true);
  return !childBool(ctx.xml, node, "isDisabled", false);
}

bool hasElementChild(pugi::xml_node node) {
  for (pugi::xml_node c = node.first_child(); c; c = c.next_sibling())
    if (c.type() == pugi::node_element) return true;
  return false;
}

// Every scalar property of a muscle, curve sub-elements as "CurveName/property".
void collectScalars(pugi::xml_node node, const std::string& prefix, std::map<std::string, double>& out) {
  for (pugi::xml_node c = node.first_child(); c; c = c.next_sibling()) {
    if (c.type() != pugi::node_element) continue;
    const std::string tag = c.name();
    if (hasElementChild(c)) {
      if (prefix.empty() && tag.size() > 5 && tag.compare(tag.size() - 5, 5, "Curve") == 0)
        collectScalars(c, tag + "/", out);
      continue;
    }
    double v = 0;
    if (parseScalar(c.child_value(), v)) out[prefix + tag] = v;
  }
}

pugi::xml_node geometryPathOf(const OsimContext& ctx, pugi::xml_node force) {
  const pugi::xml_node gp = force.child("GeometryPath");
  if (!gp) fail(ctx.xml, force, "expected a <GeometryPath>");
  return gp;
}

void readMuscle(OsimContext& ctx, pugi::xml_node node, const std::string& path) {
  model::MuscleSpec m;
  m.name = nameOf(node);
  m.type = node.name();
  m.source = {ctx.xml.path, xmlPath(node)};
  m.maxIsometricForce = childNumber(ctx.xml, node, "max_isometric_force", 0.0);
  m.optimalFiberLength = childNumber(ctx.xml, node, "optimal_fiber_length", 0.0);
  m.tendonSlackLength = childNumber(ctx.xml, node, "tendon_slack_length", 0.0);
  m.pennationAngleAtOptimal = childNumber(ctx.xml, node, "pennation_angle_at_optimal", 0.0);
  m.maxContractionVelocity = childNumber(ctx.xml, node, "max_contraction_velocity", m.maxContractionVelocity);
  if (m.maxIsometricForce < 0 || m.optimalFiberLength <= 0 || m.tendonSlackLength < 0)
    fail(ctx.xml, node, "muscle needs max_isometric_force >= 0, optimal_fiber_length > 0, tendon_slack_length >= 0");
  m.appliesForce = appliesForce(ctx, node);
  collectScalars(node, "", m.properties);
  m.path = readGeometryPath(ctx, geometryPathOf(ctx, node), path);
  ctx.spec.muscles.push_back(std::move(m));
}

void readLigament(OsimContext& ctx, pugi::xml_node node, const std::string& path) {
  model::LigamentSpec l;
  l.name = nameOf(node);
  l.source = {ctx.xml.path, xmlPath(node)};
  l.linearStiffness = childNumber(ctx.xml, node, "linear_stiffness", 0.0);
  l.slackLength = childNumber(ctx.xml, node, "slack_length", 0.0);
  l.transitionStrain = childNumber(ctx.xml, node, "transition_strain", l.transitionStrain);
  l.dampingCoefficient = childNumber(ctx.xml, node, "damping_coefficient", l.dampingCoefficient);
  if (l.slackLength <= 0) fail(ctx.xml, node, "ligament slack_length must be positive");
  l.appliesForce = appliesForce(ctx, node);
  l.path = readGeometryPath(ctx, geometryPathOf(ctx, node), path);
  ctx.spec.ligaments.push_back(std::move(l));
}

// A contact mesh socket ("/contactgeometryset/femur_implant") names the mesh by its last part.
std::string meshRef(OsimContext& ctx, pugi::xml_node force, const char* socket) {
  const pugi::xml_node s = force.child(socket);
  const std::string name = s ? lastPathComponent(text(s)) : std::string();
  if (name.empty()) fail(ctx.xml, s ? s : force, std::string("expected <") + socket + ">");
  ctx.meshRefs.push_back({name, s});
  return name;
}

void readContactForce(OsimContext& ctx, pugi::xml_node node) {
  model::ContactForceSpec c;
  c.name = nameOf(node);
  c.source = {ctx.xml.path, xmlPath(node)};
  c.targetMesh = meshRef(ctx, node, "socket_target_mesh");
  c.castingMesh = meshRef(ctx, node, "socket_casting_mesh");
  c.minProximity = childNumber(ctx.xml, node, "min_proximity", c.minProximity);
  c.maxProximity = childNumber(ctx.xml, node, "max_proximity", c.maxProximity);
  if (c.maxProximity < c.minProximity) fail(ctx.xml, node, "max_proximity is less than min_proximity");
  if (const std::string f = childText(node, "elastic_foundation_formulation"); !f.empty()) c.formulation = f;
  if (c.formulation != "linear" && c.formulation != "nonlinear")
    fail(ctx.xml, node.child("elastic_foundation_formulation"), "elastic_foundation_formulation must be linear or nonlinear");
  c.useLumpedModel = childBool(ctx.xml, node, "use_lumped_contact_model", c.useLumpedModel);
  c.appliesForce = appliesForce(ctx, node);
  ctx.spec.contacts.push_back(std::move(c));
}

std::string requiredCoordinate(const OsimContext& ctx, pugi::xml_node node) {
  const std::string c = childText(node, "coordinate");
  if (c.empty()) fail(ctx.xml, node, "expected a <coordinate>");
  return c;
}

void readSpring(OsimContext& ctx, pugi::xml_node node) {
  model::SpringGeneralizedForceSpec s;
  s.name = nameOf(node);
  s.coordinate = requiredCoordinate(ctx, node);
  s.stiffness = childNumber(ctx.xml, node, "stiffness", 0.0);
  s.restLength = childNumber(ctx.xml, node, "rest_length", 0.0);
  s.viscosity = childNumber(ctx.xml, node, "viscosity", 0.0);
  s.appliesForce = appliesForce(ctx, node);
  ctx.spec.springs.push_back(std::move(s));
}

void readCoordinateActuator(OsimContext& ctx, pugi::xml_node node) {
  model::CoordinateActuatorSpec a;
  a.name = nameOf(node);
  a.coordinate = requiredCoordinate(ctx, node);
  a.optimalForce = childNumber(ctx.xml, node, "optimal_force", a.optimalForce);
  a.minControl = childNumber(ctx.xml, node, "min_control", a.minControl);
  a.maxControl = childNumber(ctx.xml, node, "max_control", a.maxControl);
  a.appliesForce = appliesForce(ctx, node);
  ctx.spec.actuators.push_back(std::move(a));
}

}  // namespace

void readForce(OsimContext& ctx, pugi::xml_node node) {
  const std::string type = node.name();
  const std::string path = "/forceset/" + nameOf(node);
  if (type == "Millard2012EquilibriumMuscle" || type == "Thelen2003Muscle") readMuscle(ctx, node, path);
  else if (type == "Blankevoort1991Ligament") readLigament(ctx, node, path);
  else if (type == "Smith2018ArticularContactForce") readContactForce(ctx, node);
  else if (type == "SpringGeneralizedForce") readSpring(ctx, node);
  else if (type == "CoordinateActuator") readCoordinateActuator(ctx, node);
  else fail(ctx.xml, node, "unknown force type '" + type + "'; expected one of " + kForceTypes);
}

void readContactMesh(OsimContext& ctx, pugi::xml_node node, const std::string& ownerPath) {
  model::ContactMeshSpec m;
  m.name = nameOf(node);
  m.source = {ctx.xml.path, xmlPath(node)};
  const std::string path = ownerPath + "/" + m.name;
  const pugi::xml_node frame = node.child("socket_frame");
  if (!frame) fail(ctx.xml, node, "Smith2018ContactMesh without <socket_frame>");
  m.frame = resolveFrame(ctx, frame, text(frame), path);
  m.translation = childVec3(ctx.xml, node, "location", model::Vec3::Zero());
  m.orientation = childVec3(ctx.xml, node, "orientation", model::Vec3::Zero());
  m.elasticModulus = childNumber(ctx.xml, node, "elastic_modulus", 0.0);
  m.poissonsRatio = childNumber(ctx.xml, node, "poissons_ratio", 0.0);
  m.thickness = childNumber(ctx.xml, node, "thickness", 0.0);
  m.useVariableThickness = childBool(ctx.xml, node, "use_variable_thickness", false);
  m.minThickness = childNumber(ctx.xml, node, "min_thickness", 0.0);
  m.maxThickness = childNumber(ctx.xml, node, "max_thickness", 0.0);
  if (m.elasticModulus <= 0 || m.thickness <= 0 || m.poissonsRatio < 0 || m.poissonsRatio >= 0.5)
    fail(ctx.xml, node, "contact mesh needs elastic_modulus > 0, thickness > 0 and 0 <= poissons_ratio < 0.5");
  // A missing contact mesh is recorded here and becomes an error when contact is compiled.
  const std::string file = childText(node, "mesh_file");
  if (file.empty()) fail(ctx.xml, node, "Smith2018ContactMesh without <mesh_file>");
  const std::string found = findMesh(ctx.modelDir, file);
  m.meshFound = !found.empty();
  m.meshFile = m.meshFound ? found : file;
  if (m.meshFound) m.mesh = std::make_shared<const model::TriangleMesh>(readMesh(m.meshFile));
  if (const std::string back = childText(node, "mesh_back_file"); !back.empty()) {
    const std::string backFound = findMesh(ctx.modelDir, back);
    m.meshBackFound = !backFound.empty();
    m.meshBackFile = m.meshBackFound ? backFound : back;
    if (m.meshBackFound) m.backMesh = std::make_shared<const model::TriangleMesh>(readMesh(m.meshBackFile));
  }
  ctx.spec.contactMeshes.push_back(std::move(m));
}

}  // namespace myoknee::io::detail
