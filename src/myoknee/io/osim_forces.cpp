// Force elements of an .osim (muscles, ligaments, contact, springs, coordinate actuators) and
// the Smith2018 contact meshes they use.
#include "myoknee/io/mesh.h"
#include "myoknee/io/osim_reader.h"

#include <cstring>
#include <initializer_list>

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

// A curve property (element name) and the parameter it sets.
struct CurveProperty {
  const char* name;
  double* value;
};

// Sets the parameters named by the scalar children of `curve`; the others keep their values.
void readCurveProperties(pugi::xml_node curve, std::initializer_list<CurveProperty> properties) {
  for (pugi::xml_node c = curve.first_child(); c; c = c.next_sibling()) {
    if (c.type() != pugi::node_element || hasElementChild(c)) continue;
    double v = 0;
    for (const CurveProperty& p : properties)
      if (std::strcmp(c.name(), p.name) == 0 && parseScalar(c.child_value(), v)) *p.value = v;
  }
}

// The Millard2012 curve parameters from the muscle's curve elements (<ActiveForceLengthCurve>,
// <ForceVelocityCurve>, <FiberForceLengthCurve>, <TendonForceLengthCurve>, each holding its
// properties); what the file does not give keeps OpenSim's default.
model::MillardCurveParameters readCurveParameters(pugi::xml_node muscle) {
  model::MillardCurveParameters p;
  auto& a = p.activeForceLength;
  auto& v = p.forceVelocity;
  auto& f = p.fibreForceLength;
  auto& t = p.tendonForceLength;
  for (pugi::xml_node c = muscle.first_child(); c; c = c.next_sibling()) {
    if (c.type() != pugi::node_element || !hasElementChild(c)) continue;
    const std::string curve = c.name();
    if (curve == "ActiveForceLengthCurve")
      readCurveProperties(c, {{"min_norm_active_fiber_length", &a.minNormActiveFibreLength},
                              {"transition_norm_fiber_length", &a.transitionNormFibreLength},
                              {"max_norm_active_fiber_length", &a.maxNormActiveFibreLength},
                              {"shallow_ascending_slope", &a.shallowAscendingSlope},
                              {"minimum_value", &a.minimumValue}});
    else if (curve == "ForceVelocityCurve")
      readCurveProperties(c, {{"concentric_slope_at_vmax", &v.concentricSlopeAtVmax},
                              {"concentric_slope_near_vmax", &v.concentricSlopeNearVmax},
                              {"isometric_slope", &v.isometricSlope},
                              {"eccentric_slope_at_vmax", &v.eccentricSlopeAtVmax},
                              {"eccentric_slope_near_vmax", &v.eccentricSlopeNearVmax},
                              {"max_eccentric_velocity_force_multiplier", &v.maxEccentricVelocityForceMultiplier},
                              {"concentric_curviness", &v.concentricCurviness},
                              {"eccentric_curviness", &v.eccentricCurviness}});
    else if (curve == "FiberForceLengthCurve")
      readCurveProperties(c, {{"strain_at_zero_force", &f.strainAtZeroForce},
                              {"strain_at_one_norm_force", &f.strainAtOneNormForce},
                              {"stiffness_at_low_force", &f.stiffnessAtLowForce},
                              {"stiffness_at_one_norm_force", &f.stiffnessAtOneNormForce},
                              {"curviness", &f.curviness}});
    else if (curve == "TendonForceLengthCurve")
      readCurveProperties(c, {{"strain_at_one_norm_force", &t.strainAtOneNormForce},
                              {"stiffness_at_one_norm_force", &t.stiffnessAtOneNormForce},
                              {"norm_force_at_toe_end", &t.normForceAtToeEnd},
                              {"curviness", &t.curviness}});
  }
  return p;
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
  model::MuscleParameters& p = m.parameters;
  p.maxIsometricForce = childNumber(ctx.xml, node, "max_isometric_force", 0.0);
  p.optimalFibreLength = childNumber(ctx.xml, node, "optimal_fiber_length", 0.0);
  p.tendonSlackLength = childNumber(ctx.xml, node, "tendon_slack_length", 0.0);
  p.pennationAngleAtOptimal = childNumber(ctx.xml, node, "pennation_angle_at_optimal", 0.0);
  p.maxContractionVelocity = childNumber(ctx.xml, node, "max_contraction_velocity", p.maxContractionVelocity);
  if (p.maxIsometricForce < 0 || p.optimalFibreLength <= 0 || p.tendonSlackLength < 0)
    fail(ctx.xml, node, "muscle needs max_isometric_force >= 0, optimal_fiber_length > 0, tendon_slack_length >= 0");
  m.appliesForce = appliesForce(ctx, node);
  m.curveParameters = readCurveParameters(node);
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
