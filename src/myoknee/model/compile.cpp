// compile(): ModelSpec → Model on Simbody. All validation of a spec's references happens here,
// once, so that the per-frame code can index arrays without checks.
#include "myoknee/error.h"
#include "myoknee/model/custom_joint_mobilizer.h"
#include "myoknee/model/compile_contact.h"
#include "myoknee/model/frame_resolver.h"
#include "myoknee/model/model.h"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>

namespace myoknee::model {
namespace {

using SimTK::Rotation;
using SimTK::Transform;
using SVec3 = SimTK::Vec3;

SVec3 toSimTK(const model::Vec3& v) { return SVec3(v[0], v[1], v[2]); }

/// OpenSim makes the three rotation (and the three translation) axes independent: axes that no
/// coordinate drives are replaced by directions orthogonal to the driven ones. Only the driven
/// axes change the motion; Simbody needs non-degenerate axes for all three.
std::array<SVec3, 3> independentAxes(const std::array<SVec3, 3>& axes, const std::array<bool, 3>& driven) {
  std::array<SVec3, 3> out = axes;
  std::vector<SVec3> kept;
  for (int i = 0; i < 3; ++i) {
    if (out[i].norm() < 1e-12) { out[i] = SVec3(0); continue; }
    out[i] = out[i] / out[i].norm();
    if (driven[i]) kept.push_back(out[i]);
  }
  auto independentOfKept = [&](const SVec3& a) {
    if (a.norm() < 1e-12) return false;
    if (kept.size() == 1) return std::abs(SimTK::dot(a, kept[0])) < 1 - 1e-9;
    if (kept.size() == 2) return std::abs(SimTK::dot(a, SimTK::cross(kept[0], kept[1]).normalize())) > 1e-9;
    return kept.empty();
  };
  for (int i = 0; i < 3; ++i) {
    if (driven[i]) continue;
    if (!independentOfKept(out[i])) {
      if (kept.empty()) out[i] = SVec3(i == 0, i == 1, i == 2);
      else if (kept.size() == 1) {
        SVec3 t = std::abs(kept[0][0]) < 0.9 ? SVec3(1, 0, 0) : SVec3(0, 1, 0);
        out[i] = SimTK::cross(kept[0], t).normalize();
      } else {
        out[i] = SimTK::cross(kept[0], kept[1]).normalize();
      }
    }
    kept.push_back(out[i]);
  }
  return out;
}

/// Body inertia about the body origin from OpenSim's inertia about the centre of mass.
/// A non-physical inertia is replaced as OpenSim 4's Body does when Simbody rejects it: a sphere
/// whose moments are |(Ixx, Iyy, Izz)| / √3, no products.
SimTK::MassProperties massPropertiesAboutOrigin(const BodySpec& b, bool physical) {
  const SVec3 com = toSimTK(b.massCenter);
  const auto& I = b.inertia;
  SimTK::Inertia I_Bc = physical ? SimTK::Inertia(SVec3(I[0], I[1], I[2]), SVec3(I[3], I[4], I[5]))
                                 : SimTK::Inertia(SVec3(SVec3(I[0], I[1], I[2]).norm() / std::sqrt(3.0)), SVec3(0));
  return SimTK::MassProperties(b.mass, com, I_Bc.shiftFromMassCenter(com, b.mass));
}

/// True when the inertia about the centre of mass is physically possible.
bool physicalInertia(const BodySpec& b) {
  const auto& I = b.inertia;
  const double slop = 1e-9 * std::max(1.0, I[0] + I[1] + I[2]);
  return I[0] >= -slop && I[1] >= -slop && I[2] >= -slop && I[0] + I[1] + slop >= I[2] && I[0] + I[2] + slop >= I[1] &&
         I[1] + I[2] + slop >= I[0] && I[0] + slop >= std::abs(2 * I[5]) && I[1] + slop >= std::abs(2 * I[4]) &&
         I[2] + slop >= std::abs(2 * I[3]);
}

/// A moving point's body-frame location at the coordinates' default values.
SVec3 pointLocationAt(const PathPoint& p, const Model& m) {
  SVec3 p_F = p.p_F;
  for (int k = 0; k < 3; ++k)
    if (p.location[k]) p_F[k] = p.location[k]->calc(m.coordinates()[p.locationCoordinate[k].value].defaultValue);
  return p.X_BF * p_F;
}

}  // namespace

double Model::totalMass() const {
  double m = 0;
  for (const auto& b : bodies_) m += b.mass;
  return m;
}

std::optional<CoordinateId> Model::findCoordinate(const std::string& name) const {
  auto it = coordinateIndex_.find(name);
  if (it == coordinateIndex_.end()) return std::nullopt;
  return CoordinateId{it->second};
}
std::optional<BodyId> Model::findBody(const std::string& name) const {
  auto it = bodyIndex_.find(name);
  if (it == bodyIndex_.end()) return std::nullopt;
  return BodyId{it->second};
}
std::optional<MarkerId> Model::findMarker(const std::string& name) const {
  auto it = markerIndex_.find(name);
  if (it == markerIndex_.end()) return std::nullopt;
  return MarkerId{it->second};
}
CoordinateId Model::requireCoordinate(const std::string& name, const std::string& context) const {
  if (auto id = findCoordinate(name)) return *id;
  throw InputError(inputMessage(context, "", fmt::format("coordinate '{}' does not exist in model '{}'", name, name_)));
}
BodyId Model::requireBody(const std::string& name, const std::string& context) const {
  if (auto id = findBody(name)) return *id;
  throw InputError(inputMessage(context, "", fmt::format("body '{}' does not exist in model '{}'", name, name_)));
}

namespace detail {

/// compile()'s stages, in the order compile() runs them. Each validates its part of the spec and
/// fills its part of the Model; the look-ups they share (frames, specs by name, the built
/// mobilizers, wrap objects by name) live here for the duration of one compile().
class ModelCompiler {
 public:
  ModelCompiler(const ModelSpec& spec, const CompileOptions& options)
      : spec_(spec), options_(options), model_(new Model()), m_(*model_), frames_(spec) {}

  /// The Simbody system, ground and the spec's bodies (not yet mobilized).
  void addBodies();
  /// The joints as mobilizers, in tree order from ground.
  void addMobilizers();
  /// Realizes the system's topology into the default state.
  void realizeDefaultState();
  /// The coordinates in joint order with their q indices, at their default values.
  void addCoordinates();
  void addCouplers();
  void addMarkers();
  void addWrapObjects();
  void addLigaments();
  void addMuscles();
  /// Contact meshes on their bodies, and the pairs (compile_contact.cpp), when options ask for them.
  void addContacts();
  void addSprings();
  void addActuators();
  std::unique_ptr<const Model> finish() { return std::move(model_); }

 private:
  /// A joint whose parent and child frames are resolved, waiting for its parent body's mobilizer.
  struct PendingJoint {
    const JointSpec* joint;
    ResolvedFrame parent, child;
  };
  std::vector<PendingJoint> resolveJoints() const;
  SimTK::MobilizedBody addMobilizer(const PendingJoint& p);
  SimTK::MobilizedBody addCustomJoint(const JointSpec& j, const std::string& where, SimTK::MobilizedBody& parent,
                                      const Transform& X_PF, const SimTK::Body::Rigid& body, const Transform& X_BM);
  GeometryPath compilePath(const PathSpec& ps, const std::string& where) const;
  PathPoint compilePathPoint(const PathPointSpec& pt, const std::string& where) const;
  BodyId bodyId(const ResolvedFrame& f) const { return BodyId{m_.bodyIndex_.at(f.body)}; }
  static std::string jointWhere(const JointSpec& j) {
    return j.source.xmlPath.empty() ? fmt::format("joint '{}'", j.name) : j.source.xmlPath;
  }

  const ModelSpec& spec_;
  const CompileOptions& options_;
  std::unique_ptr<Model> model_;
  Model& m_;
  FrameResolver frames_;
  std::map<std::string, const BodySpec*> bodySpecs_;
  std::map<std::string, const CoordinateSpec*> coordinateSpecs_;  ///< each owned by one joint
  std::map<std::string, SimTK::MobilizedBody> built_;              ///< body name → its mobilized body
  std::vector<std::pair<const JointSpec*, SimTK::MobilizedBody>> jointMobods_;  ///< in tree order
  std::map<std::string, int> wrapIndex_;
};

void ModelCompiler::addBodies() {
  m_.name_ = spec_.name;
  m_.spec_ = spec_;
  m_.gravity_ = toSimTK(spec_.gravity);
  m_.system_ = std::make_unique<SimTK::MultibodySystem>();
  m_.matter_ = std::make_unique<SimTK::SimbodyMatterSubsystem>(*m_.system_);
  m_.forces_ = std::make_unique<SimTK::GeneralForceSubsystem>(*m_.system_);

  // Bodies: ground first, then the spec's bodies in order.
  m_.bodies_.push_back(Body{"ground", SimTK::GroundIndex, 0.0, SVec3(0)});
  m_.bodyIndex_["ground"] = 0;
  for (const auto& b : spec_.bodies) {
    if (m_.bodyIndex_.count(b.name))
      throw InputError(inputMessage(spec_.file, b.source.xmlPath, fmt::format("duplicate body name '{}'", b.name)));
    m_.bodyIndex_[b.name] = static_cast<int>(m_.bodies_.size());
    m_.bodies_.push_back(Body{b.name, SimTK::MobilizedBodyIndex(), b.mass, toSimTK(b.massCenter)});
    bodySpecs_[b.name] = &b;
  }
}

std::vector<ModelCompiler::PendingJoint> ModelCompiler::resolveJoints() const {
  std::map<std::string, std::string> parentJointOf;
  std::vector<PendingJoint> pending;
  for (const auto& j : spec_.joints) {
    const std::string where = jointWhere(j);
    PendingJoint p{&j, frames_.resolve(j.parentFrame, where), frames_.resolve(j.childFrame, where)};
    if (p.child.body == "ground")
      throw InputError(inputMessage(spec_.file, where, "ground cannot be the child of a joint"));
    if (parentJointOf.count(p.child.body))
      throw InputError(inputMessage(spec_.file, where,
          fmt::format("body '{}' already has parent joint '{}'; closed loops are not supported", p.child.body, parentJointOf[p.child.body])));
    parentJointOf[p.child.body] = j.name;
    pending.push_back(p);
  }
  return pending;
}

void ModelCompiler::addMobilizers() {
  // Coordinates by name, each owned by one joint.
  for (const auto& c : spec_.coordinates) {
    if (coordinateSpecs_.count(c.name))
      throw InputError(inputMessage(spec_.file, "", fmt::format("duplicate coordinate name '{}'", c.name)));
    coordinateSpecs_[c.name] = &c;
  }
  built_["ground"] = m_.matter_->Ground();

  // Joints in tree order: a joint is built once its parent body exists.
  std::vector<PendingJoint> pending = resolveJoints();
  while (!pending.empty()) {
    bool progress = false;
    for (auto it = pending.begin(); it != pending.end();) {
      if (!built_.count(it->parent.body)) { ++it; continue; }
      const SimTK::MobilizedBody mobod = addMobilizer(*it);
      built_[it->child.body] = mobod;
      m_.bodies_[m_.bodyIndex_.at(it->child.body)].mobod = mobod.getMobilizedBodyIndex();
      jointMobods_.emplace_back(it->joint, mobod);
      it = pending.erase(it);
      progress = true;
    }
    if (!progress) {
      std::string names;
      for (const auto& p : pending) names += (names.empty() ? "" : ", ") + p.joint->name;
      throw InputError(inputMessage(spec_.file, "JointSet",
          fmt::format("joints not connected to ground (their parent bodies have no path to ground): {}", names)));
    }
  }
  for (const auto& b : m_.bodies_)
    if (!b.mobod.isValid())
      throw InputError(inputMessage(spec_.file, fmt::format("body '{}'", b.name), "has no joint connecting it to the model"));
}

SimTK::MobilizedBody ModelCompiler::addMobilizer(const PendingJoint& p) {
  const JointSpec& j = *p.joint;
  const std::string where = jointWhere(j);
  const BodySpec& bs = *bodySpecs_.at(p.child.body);
  const bool physical = physicalInertia(bs);
  if (!physical)
    m_.warnings_.push_back(fmt::format("body '{}': inertia {} {} {} {} {} {} is not physically possible; replaced, as OpenSim 4 does, by a sphere with moments |(Ixx, Iyy, Izz)|/sqrt(3)",
                                       bs.name, bs.inertia[0], bs.inertia[1], bs.inertia[2], bs.inertia[3], bs.inertia[4], bs.inertia[5]));
  SimTK::Body::Rigid body(massPropertiesAboutOrigin(bs, physical));
  SimTK::MobilizedBody& parent = built_.at(p.parent.body);
  const Transform& X_PF = p.parent.X_BF;
  const Transform& X_BM = p.child.X_BF;

  // Each coordinate of the joint must exist and belong to it.
  for (const auto& cn : j.coordinates) {
    auto cs = coordinateSpecs_.find(cn);
    if (cs == coordinateSpecs_.end())
      throw InputError(inputMessage(spec_.file, where, fmt::format("joint coordinate '{}' has no Coordinate definition", cn)));
  }

  switch (j.type) {
    case JointType::Weld:
      if (!j.coordinates.empty()) throw InputError(inputMessage(spec_.file, where, "a WeldJoint has no coordinates"));
      return SimTK::MobilizedBody::Weld(parent, X_PF, body, X_BM);
    case JointType::Pin:
      if (j.coordinates.size() != 1) throw InputError(inputMessage(spec_.file, where, "a PinJoint needs exactly one coordinate"));
      return SimTK::MobilizedBody::Pin(parent, X_PF, body, X_BM);
    case JointType::Custom:
      return addCustomJoint(j, where, parent, X_PF, body, X_BM);
  }
  return SimTK::MobilizedBody();
}

SimTK::MobilizedBody ModelCompiler::addCustomJoint(const JointSpec& j, const std::string& where, SimTK::MobilizedBody& parent,
                                                   const Transform& X_PF, const SimTK::Body::Rigid& body, const Transform& X_BM) {
  CustomJointAxes axes;
  std::array<SVec3, 3> rot, trans;
  std::array<bool, 3> rotDriven{}, transDriven{};
  for (int a = 0; a < 6; ++a) {
    const TransformAxisSpec& ax = j.axes[a];
    if (ax.coordinates.size() > 1)
      throw InputError(inputMessage(spec_.file, where,
          fmt::format("TransformAxis {} depends on {} coordinates; only functions of one coordinate are supported", a + 1, ax.coordinates.size())));
    for (const auto& cn : ax.coordinates) {
      auto pos = std::find(j.coordinates.begin(), j.coordinates.end(), cn);
      if (pos == j.coordinates.end())
        throw InputError(inputMessage(spec_.file, where, fmt::format("TransformAxis {} uses coordinate '{}', which is not one of the joint's coordinates", a + 1, cn)));
      axes.coordinate[a] = static_cast<int>(pos - j.coordinates.begin());
    }
    try {
      axes.function[a] = std::make_shared<Function1D>(ax.function);
    } catch (const InputError& e) {
      throw InputError(inputMessage(spec_.file, where, fmt::format("TransformAxis {}: {}", a + 1, e.what())));
    }
    const bool driven = axes.coordinate[a] >= 0 || ax.function.kind != FunctionSpec::Kind::Constant || ax.function.value != 0.0;
    (a < 3 ? rot[a] : trans[a - 3]) = toSimTK(ax.axis);
    (a < 3 ? rotDriven[a] : transDriven[a - 3]) = driven;
  }
  rot = independentAxes(rot, rotDriven);
  trans = independentAxes(trans, transDriven);
  for (int a = 0; a < 3; ++a) {
    axes.axis[a] = SimTK::UnitVec3(rot[a]);
    axes.axis[a + 3] = SimTK::UnitVec3(trans[a]);
  }
  return addCustomJointMobilizer(*m_.matter_, parent, X_PF, body, X_BM, static_cast<int>(j.coordinates.size()), axes,
                                 options_.customJointBias);
}

void ModelCompiler::realizeDefaultState() {
  m_.defaultState_ = m_.system_->realizeTopology();
  m_.system_->realizeModel(m_.defaultState_);
  // Every mobilizer used here has q̇ = u, so a coordinate's q index is also its u index.
  if (m_.defaultState_.getNQ() != m_.defaultState_.getNU())
    throw std::logic_error("compile: a mobilizer with nq != nu was created");
}

void ModelCompiler::addCoordinates() {
  // Coordinates in joint order, each with its index into the State's q.
  for (const auto& [j, mobod] : jointMobods_) {
    const SimTK::QIndex q0 = mobod.getFirstQIndex(m_.defaultState_);
    for (size_t k = 0; k < j->coordinates.size(); ++k) {
      const CoordinateSpec& cs = *coordinateSpecs_.at(j->coordinates[k]);
      Coordinate c;
      c.name = cs.name;
      c.joint = j->name;
      c.motionType = cs.motionType;
      c.opensim4MotionType = cs.opensim4MotionType.value_or(cs.motionType);
      c.q = SimTK::QIndex(q0 + static_cast<int>(k));
      c.defaultValue = cs.defaultValue;
      c.rangeMin = cs.rangeMin;
      c.rangeMax = cs.rangeMax;
      c.clamped = cs.clamped;
      c.locked = cs.locked;
      c.prescribed = cs.prescribed;
      m_.coordinateIndex_[c.name] = static_cast<int>(m_.coordinates_.size());
      m_.coordinates_.push_back(c);
    }
  }
  for (const auto& cs : spec_.coordinates)
    if (!m_.coordinateIndex_.count(cs.name))
      throw InputError(inputMessage(spec_.file, fmt::format("coordinate '{}'", cs.name), "is not used by any joint"));

  for (const auto& q0 : m_.coordinates_) m_.defaultState_.updQ()[q0.q] = q0.defaultValue;
}

void ModelCompiler::addCouplers() {
  // Coupler constraints: dependent = scale · f(independent).
  for (const auto& cc : spec_.couplers) {
    if (!cc.enabled) continue;
    const std::string where = fmt::format("CoordinateCouplerConstraint '{}'", cc.name);
    if (cc.independentCoordinates.size() != 1)
      throw InputError(inputMessage(spec_.file, where, "only one independent coordinate is supported"));
    Coupler c;
    c.name = cc.name;
    c.independent = m_.requireCoordinate(cc.independentCoordinates[0], spec_.file + ": " + where);
    c.dependent = m_.requireCoordinate(cc.dependentCoordinate, spec_.file + ": " + where);
    c.function = std::make_shared<Function1D>(cc.function);
    c.scale = cc.scaleFactor;
    m_.coordinates_[c.dependent.value].dependent = true;
    m_.couplers_.push_back(c);
  }
}

void ModelCompiler::addMarkers() {
  // Markers on their bodies.
  for (const auto& ms : spec_.markers) {
    const ResolvedFrame f = frames_.resolve(ms.frame, fmt::format("marker '{}'", ms.name));
    Marker mk{ms.name, bodyId(f), f.X_BF * toSimTK(ms.location), ms.fixed};
    m_.markerIndex_[mk.name] = static_cast<int>(m_.markers_.size());
    m_.markers_.push_back(mk);
  }
}

void ModelCompiler::addWrapObjects() {
  // Wrap objects on their bodies: X_BW from the frame, translation and xyz_body_rotation.
  for (const auto& ws : spec_.wrapObjects) {
    const std::string where = fmt::format("wrap object '{}'", ws.name);
    const ResolvedFrame f = frames_.resolve(ws.frame, where);
    WrapObject w;
    w.name = ws.name;
    w.body = bodyId(f);
    w.X_BW = f.X_BF * Transform(bodyFixedXYZ(ws.xyzBodyRotation), toSimTK(ws.translation));
    w.active = ws.active;
    if (!parseQuadrant(ws.quadrant, w.quadrant))
      throw InputError(inputMessage(spec_.file, where, fmt::format("quadrant '{}': expected all, x, y, z with an optional + or -", ws.quadrant)));
    switch (ws.kind) {
      case WrapObjectSpec::Kind::Ellipsoid: w.kind = WrapObject::Kind::Ellipsoid; w.radii = toSimTK(ws.dimensions); break;
      case WrapObjectSpec::Kind::Cylinder: w.kind = WrapObject::Kind::Cylinder; w.radii = SVec3(ws.radius); w.length = ws.length; break;
      case WrapObjectSpec::Kind::Sphere: w.kind = WrapObject::Kind::Sphere; w.radii = SVec3(ws.radius); break;
      case WrapObjectSpec::Kind::Torus: w.kind = WrapObject::Kind::Torus; w.radii = SVec3(ws.innerRadius, ws.outerRadius, 0); break;
    }
    const bool torus = w.kind == WrapObject::Kind::Torus;
    if (torus ? !(ws.innerRadius > 0 && ws.outerRadius > ws.innerRadius) : !(w.radii[0] > 0 && w.radii[1] > 0 && w.radii[2] > 0))
      throw InputError(inputMessage(spec_.file, where, torus ? "a torus needs 0 < inner_radius < outer_radius" : "radius / dimensions must be > 0"));
    if (wrapIndex_.count(ws.name))
      throw InputError(inputMessage(spec_.file, where, "duplicate wrap object name"));
    wrapIndex_[ws.name] = static_cast<int>(m_.wrapObjects_.size());
    m_.wrapObjects_.push_back(w);
  }
}

PathPoint ModelCompiler::compilePathPoint(const PathPointSpec& pt, const std::string& where) const {
  const std::string pwhere = where + " path point '" + pt.name + "'";
  const ResolvedFrame f = frames_.resolve(pt.frame, pwhere);
  PathPoint p;
  p.body = bodyId(f);
  p.p_B = f.X_BF * toSimTK(pt.location);
  if (pt.kind == PathPointSpec::Kind::Conditional) {
    p.coordinate = m_.requireCoordinate(pt.coordinate, spec_.file + ": " + where + " ConditionalPathPoint '" + pt.name + "'");
    p.rangeMin = pt.rangeMin;
    p.rangeMax = pt.rangeMax;
  }
  if (pt.kind == PathPointSpec::Kind::Moving) {
    p.X_BF = f.X_BF;
    p.p_F = toSimTK(pt.location);
    const std::optional<FunctionSpec>* fns[3] = {&pt.xLocation, &pt.yLocation, &pt.zLocation};
    const std::string* cs[3] = {&pt.xCoordinate, &pt.yCoordinate, &pt.zCoordinate};
    for (int k = 0; k < 3; ++k) {
      if (!fns[k]->has_value()) continue;
      p.locationCoordinate[k] = m_.requireCoordinate(*cs[k], spec_.file + ": " + pwhere);
      try {
        p.location[k] = std::make_shared<Function1D>(**fns[k]);
      } catch (const InputError& e) {
        throw InputError(inputMessage(spec_.file, pwhere, e.what()));
      }
    }
    if (p.moving()) p.p_B = pointLocationAt(p, m_);
  }
  return p;
}

GeometryPath ModelCompiler::compilePath(const PathSpec& ps, const std::string& where) const {
  // Geometry paths: points resolved to bodies, moving-point functions compiled, wraps resolved.
  GeometryPath path;
  for (const auto& pt : ps.points) path.points.push_back(compilePathPoint(pt, where));
  if (path.points.size() < 2)
    throw InputError(inputMessage(spec_.file, where, "a path needs at least two path points"));
  const int n = static_cast<int>(path.points.size());
  for (const auto& pw : ps.wraps) {
    auto it = wrapIndex_.find(pw.wrapObject);
    if (it == wrapIndex_.end())
      throw InputError(inputMessage(spec_.file, where, fmt::format("PathWrap refers to unknown wrap object '{}'", pw.wrapObject)));
    PathWrap w;
    w.object = it->second;
    w.method = pw.method;
    if (!parseEllipsoidMethod(pw.method, w.ellipsoidMethod))
      throw InputError(inputMessage(spec_.file, where, fmt::format("PathWrap method '{}' is not hybrid, midpoint or axial", pw.method)));
    w.rangeBegin = pw.rangeBegin < 1 ? 0 : pw.rangeBegin - 1;
    w.rangeEnd = pw.rangeEnd < 1 ? n - 1 : pw.rangeEnd - 1;
    if (w.rangeBegin >= n || w.rangeEnd >= n)
      throw InputError(inputMessage(spec_.file, where, fmt::format("PathWrap range {} {} is outside the path's {} points", pw.rangeBegin, pw.rangeEnd, n)));
    path.wraps.push_back(w);
  }
  return path;
}

void ModelCompiler::addLigaments() {
  for (const auto& ls : spec_.ligaments) {
    if (!ls.appliesForce) continue;
    const std::string where = ls.source.xmlPath.empty() ? "Blankevoort1991Ligament '" + ls.name + "'" : ls.source.xmlPath;
    if (!(ls.slackLength > 0) || !(ls.linearStiffness >= 0))
      throw InputError(inputMessage(spec_.file, where, "slack_length must be > 0 and linear_stiffness >= 0"));
    Ligament l;
    l.name = ls.name;
    l.parameters = BlankevoortParameters{ls.linearStiffness, ls.slackLength, ls.transitionStrain, ls.dampingCoefficient};
    l.path = compilePath(ls.path, where);
    m_.ligaments_.push_back(std::move(l));
  }
}

void ModelCompiler::addMuscles() {
  for (const auto& ms : spec_.muscles) {
    const std::string where = ms.source.xmlPath.empty() ? "muscle '" + ms.name + "'" : ms.source.xmlPath;
    Muscle mu;
    mu.name = ms.name;
    mu.type = ms.type;
    mu.parameters = ms.parameters;
    mu.curveParameters = ms.curveParameters;
    mu.appliesForce = ms.appliesForce;
    mu.path = compilePath(ms.path, where);
    m_.muscles_.push_back(std::move(mu));
  }
}

void ModelCompiler::addContacts() {
  if (!options_.contact) return;
  detail::compileContacts(
      spec_,
      [&](const std::string& frame, const std::string& where) {
        const ResolvedFrame f = frames_.resolve(frame, where);
        return std::make_pair(bodyId(f), f.X_BF);
      },
      m_.contactMeshes_, m_.contacts_);
}

void ModelCompiler::addSprings() {
  for (const auto& s : spec_.springs) {
    if (!s.appliesForce) continue;
    m_.springs_.push_back(Spring{s.name, m_.requireCoordinate(s.coordinate, spec_.file + ": SpringGeneralizedForce '" + s.name + "'"),
                                 s.stiffness, s.restLength, s.viscosity});
  }
}

void ModelCompiler::addActuators() {
  for (const auto& a : spec_.actuators) {
    if (!a.appliesForce) continue;
    const double inf = std::numeric_limits<double>::infinity();
    m_.actuators_.push_back(CoordinateActuator{
        a.name, m_.requireCoordinate(a.coordinate, spec_.file + ": CoordinateActuator '" + a.name + "'"), a.optimalForce,
        a.minControl <= -1e9 ? -inf : a.minControl, a.maxControl >= 1e9 ? inf : a.maxControl});
  }
}

}  // namespace detail

std::unique_ptr<const Model> compile(const ModelSpec& spec, const CompileOptions& options) {
  detail::ModelCompiler c(spec, options);
  c.addBodies();
  c.addMobilizers();
  c.realizeDefaultState();
  c.addCoordinates();
  c.addCouplers();
  c.addMarkers();
  c.addWrapObjects();
  c.addLigaments();
  c.addMuscles();
  c.addContacts();
  c.addSprings();
  c.addActuators();
  return c.finish();
}

}  // namespace myoknee::model
