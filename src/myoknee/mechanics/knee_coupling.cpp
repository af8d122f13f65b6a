#include "myoknee/mechanics/knee_coupling.h"

#include "myoknee/error.h"
#include "myoknee/model/data.h"
#include "myoknee/model/model.h"
#include "myoknee/model/realize.h"
#include "myoknee/muscle/path.h"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

namespace myoknee::mechanics {
namespace {

using model::FunctionSpec;
using model::JointSpec;
using model::ModelSpec;
using model::Vec3;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool contains(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

const JointSpec* findJoint(const ModelSpec& spec, const std::string& name) {
  for (const JointSpec& j : spec.joints)
    if (j.name == name) return &j;
  return nullptr;
}

const model::CoordinateSpec* findCoordinate(const ModelSpec& spec, const std::string& name) {
  for (const model::CoordinateSpec& c : spec.coordinates)
    if (c.name == name) return &c;
  return nullptr;
}

/// The body a frame is fixed on, and the frame's pose in it (FrameSpec chains: translation, then
/// body-fixed x-y-z rotation). Ground is "ground".
struct BodyPoint {
  std::string body;
  Eigen::Isometry3d X_BF = Eigen::Isometry3d::Identity();
};

BodyPoint bodyOfFrame(const ModelSpec& spec, const std::string& frame) {
  BodyPoint r;
  std::string f = frame;
  for (int depth = 0; depth < 64; ++depth) {
    const model::FrameSpec* fs = nullptr;
    for (const model::FrameSpec& s : spec.frames)
      if (s.name == f) fs = &s;
    if (!fs) break;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = fs->translation;
    X.linear() = (Eigen::AngleAxisd(fs->orientation.x(), Vec3::UnitX()) * Eigen::AngleAxisd(fs->orientation.y(), Vec3::UnitY()) *
                  Eigen::AngleAxisd(fs->orientation.z(), Vec3::UnitZ()))
                     .toRotationMatrix();
    r.X_BF = X * r.X_BF;
    f = fs->parent;
  }
  r.body = f;
  return r;
}

/// The child body of a joint and, for each body, its parent body (from the joints' frames).
std::map<std::string, std::string> parentBodies(const ModelSpec& spec) {
  std::map<std::string, std::string> parent;
  for (const JointSpec& j : spec.joints) parent[bodyOfFrame(spec, j.childFrame).body] = bodyOfFrame(spec, j.parentFrame).body;
  return parent;
}

/// True when `body` is `root` or below it in the tree.
bool inSubtree(const std::map<std::string, std::string>& parent, std::string body, const std::string& root) {
  for (int depth = 0; depth < 256; ++depth) {
    if (body == root) return true;
    const auto it = parent.find(body);
    if (it == parent.end()) return false;
    body = it->second;
  }
  return false;
}

/// The knee joint: the flexion coordinate's, or the one knee joint with secondary coordinates.
const JointSpec& findKnee(const ModelSpec& spec, const std::vector<io::NamedFunction>& functions, const std::string& functionsFile,
                          std::string& flexion) {
  if (!flexion.empty()) {
    const model::CoordinateSpec* c = findCoordinate(spec, flexion);
    if (!c) throw InputError(inputMessage(spec.file, "JointSet", fmt::format("a coordinate '{}' (the knee flexion to couple to)", flexion)));
    const JointSpec& j = *findJoint(spec, c->joint);
    if (j.type != model::JointType::Custom || j.coordinates.size() < 2)
      throw InputError(inputMessage(spec.file, "joint " + j.name,
                                    fmt::format("a knee with secondary coordinates (a CustomJoint with more than one coordinate) for "
                                                "flexion '{}'; it has {}", flexion, j.coordinates.size())));
    return j;
  }
  std::vector<const JointSpec*> knees;
  for (const JointSpec& j : spec.joints)
    if (j.type == model::JointType::Custom && j.coordinates.size() > 1 && lower(j.name).find("knee") != std::string::npos) knees.push_back(&j);
  if (knees.size() > 1) {
    // The knee whose secondary coordinates the functions name.
    std::vector<const JointSpec*> named;
    for (const JointSpec* j : knees)
      for (size_t i = 1; i < j->coordinates.size(); ++i)
        if (io::findFunction(functions, j->coordinates[i])) {
          named.push_back(j);
          break;
        }
    knees = named;
  }
  if (knees.empty())
    throw InputError(inputMessage(spec.file, "JointSet",
                                  "a knee joint with secondary coordinates (a CustomJoint whose name holds 'knee', with more than one "
                                  "coordinate); name its flexion with --flexion"));
  if (knees.size() > 1)
    throw InputError(inputMessage(functionsFile, "FunctionSet",
                                  fmt::format("functions of one knee; they name coordinates of {} and {}: choose with --flexion",
                                              knees[0]->name, knees[1]->name)));
  flexion = knees[0]->coordinates[0];
  return *knees[0];
}

/// The patellofemoral joint (nullptr: none): named, or the joint named *pf* / *patell* on the
/// knee's parent body.
const JointSpec* findPatella(const ModelSpec& spec, const JointSpec& knee, const std::vector<io::NamedFunction>& functions,
                             const std::string& name) {
  if (name == "none") return nullptr;
  if (!name.empty()) {
    const JointSpec* j = findJoint(spec, name);
    if (!j || j == &knee || j->type != model::JointType::Custom || j->coordinates.empty())
      throw InputError(inputMessage(spec.file, "JointSet", fmt::format("a patellofemoral CustomJoint '{}' with coordinates, other than the knee", name)));
    return j;
  }
  const std::string femur = bodyOfFrame(spec, knee.parentFrame).body;
  std::vector<const JointSpec*> found;
  for (const JointSpec& j : spec.joints) {
    const std::string n = lower(j.name);
    if (&j == &knee || j.type != model::JointType::Custom || j.coordinates.empty()) continue;
    if ((n.find("pf") != std::string::npos || n.find("patell") != std::string::npos) && bodyOfFrame(spec, j.parentFrame).body == femur)
      found.push_back(&j);
  }
  if (found.size() > 1) {
    std::vector<const JointSpec*> named;
    for (const JointSpec* j : found)
      if (io::findFunction(functions, j->coordinates[0])) named.push_back(j);
    found = named;
  }
  if (found.size() > 1)
    throw InputError(inputMessage(spec.file, "JointSet", fmt::format("one patellofemoral joint on {}; found {} and {}: choose with --patella-joint",
                                                                     femur, found[0]->name, found[1]->name)));
  return found.empty() ? nullptr : found[0];
}

/// The secondary coordinates' functions, in joint order; every function of the file must be one.
std::vector<std::pair<std::string, FunctionSpec>> secondaryFunctions(const std::vector<const JointSpec*>& joints, const std::string& flexion,
                                                                     const std::vector<io::NamedFunction>& functions,
                                                                     const std::string& functionsFile) {
  std::vector<std::pair<std::string, FunctionSpec>> out;
  std::vector<bool> used(functions.size(), false);
  std::string names;
  for (const JointSpec* j : joints)
    for (const std::string& c : j->coordinates) {
      if (c == flexion) continue;
      names += (names.empty() ? "" : " ") + c;
      const io::NamedFunction* fn = nullptr;
      for (size_t i = 0; i < functions.size(); ++i)
        if (io::namesCoordinate(functions[i].name, j->name, c)) fn = &functions[i], used[i] = true;
      if (!fn)
        throw InputError(inputMessage(functionsFile, "FunctionSet",
                                      fmt::format("a function for secondary coordinate '{}' of joint {} (named {} or {})", c, j->name, c,
                                                  io::coordinatePath(j->name, c))));
      out.emplace_back(c, fn->function);
    }
  for (size_t i = 0; i < functions.size(); ++i)
    if (!used[i])
      throw InputError(inputMessage(functionsFile, functions[i].name,
                                    fmt::format("a function of one of the knee's secondary coordinates ({}){}", names,
                                                io::findFunction({functions[i]}, flexion) ? "; this one names the flexion itself" : "")));
  return out;
}

/// Nothing else of the model may depend on a secondary coordinate once it is removed.
void checkNoOtherUse(const ModelSpec& spec, const std::vector<std::string>& secondary) {
  for (const model::CouplerConstraintSpec& k : spec.couplers)
    for (const std::string& c : k.independentCoordinates)
      if (contains(secondary, c) || contains(secondary, k.dependentCoordinate))
        throw InputError(inputMessage(spec.file, "constraint " + k.name,
                                      fmt::format("no constraint on the secondary coordinate {} (it is removed)", contains(secondary, c) ? c : k.dependentCoordinate)));
  const auto checkPath = [&](const model::PathSpec& path, const std::string& owner) {
    for (const model::PathPointSpec& p : path.points)
      for (const std::string* c : {&p.coordinate, &p.xCoordinate, &p.yCoordinate, &p.zCoordinate})
        if (contains(secondary, *c))
          throw InputError(inputMessage(spec.file, owner + " path point " + p.name,
                                        fmt::format("a path point that does not depend on the secondary coordinate {} (it is removed)", *c)));
  };
  for (const auto& m : spec.muscles) checkPath(m.path, "muscle " + m.name);
  for (const auto& l : spec.ligaments) checkPath(l.path, "ligament " + l.name);
}

/// The coupled joints' axes: each axis of a secondary coordinate becomes its composed function of
/// the flexion (knee) or the patella coordinate.
void planAxes(const ModelSpec& spec, const std::vector<const JointSpec*>& joints, const std::string& flexion,
              const std::vector<std::pair<std::string, FunctionSpec>>& functions, const std::string& patellaCoordinate,
              io::OsimKneeCoupling& out) {
  static const char* axisNames[6] = {"rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"};
  for (const JointSpec* j : joints)
    for (int i = 0; i < 6; ++i) {
      const model::TransformAxisSpec& ax = j->axes[static_cast<size_t>(i)];
      const std::string what = fmt::format("joint {} {}", j->name, axisNames[i]);
      if (ax.coordinates.empty() || (ax.coordinates.size() == 1 && ax.coordinates[0] == flexion)) continue;
      if (ax.coordinates.size() > 1) throw InputError(inputMessage(spec.file, what, "a TransformAxis of at most one coordinate"));
      const auto f = std::find_if(functions.begin(), functions.end(), [&](const auto& p) { return p.first == ax.coordinates[0]; });
      const FunctionSpec& g = ax.function;
      if (g.kind != FunctionSpec::Kind::Linear || g.coefficients.size() != 2)
        throw InputError(inputMessage(spec.file, what,
                                      fmt::format("a LinearFunction of its secondary coordinate {} (the function of flexion is composed "
                                                  "with it)", ax.coordinates[0])));
      io::OsimKneeCoupling::Axis a;
      a.joint = j->name;
      a.index = i;
      a.coordinate = j == joints[0] ? flexion : patellaCoordinate;
      a.function = composeLinear(f->second, g.coefficients[0], g.coefficients[1], what);
      out.axes.push_back(std::move(a));
    }
}

/// Ligaments and contacts across a coupled joint, springs and actuators on secondary coordinates.
void planRemovedForces(const ModelSpec& spec, const std::vector<const JointSpec*>& joints, const std::vector<std::string>& secondary,
                       io::OsimKneeCoupling& out) {
  const auto parent = parentBodies(spec);
  std::vector<std::string> children;
  for (const JointSpec* j : joints) children.push_back(bodyOfFrame(spec, j->childFrame).body);
  // Bodies on both sides of a coupled joint: some below its child, some not.
  const auto crosses = [&](const std::vector<std::string>& bodies) {
    for (const std::string& c : children) {
      int below = 0;
      for (const std::string& b : bodies) below += inSubtree(parent, b, c) ? 1 : 0;
      if (below > 0 && below < static_cast<int>(bodies.size())) return true;
    }
    return false;
  };
  for (const auto& l : spec.ligaments) {
    std::vector<std::string> bodies;
    for (const auto& p : l.path.points) bodies.push_back(bodyOfFrame(spec, p.frame).body);
    if (crosses(bodies)) out.removedForces.push_back(l.name);
  }
  std::map<std::string, std::string> meshBody;
  for (const auto& m : spec.contactMeshes) meshBody[m.name] = bodyOfFrame(spec, m.frame).body;
  std::set<std::string> kept;
  for (const auto& c : spec.contacts) {
    if (crosses({meshBody[c.targetMesh], meshBody[c.castingMesh]})) out.removedForces.push_back(c.name);
    else kept.insert(c.targetMesh), kept.insert(c.castingMesh);
  }
  for (const auto& c : spec.contacts)
    for (const std::string* m : {&c.targetMesh, &c.castingMesh})
      if (contains(out.removedForces, c.name) && !kept.count(*m) && !contains(out.removedContactMeshes, *m)) out.removedContactMeshes.push_back(*m);
  for (const auto& s : spec.springs)
    if (contains(secondary, s.coordinate)) out.removedForces.push_back(s.name);
  for (const auto& a : spec.actuators)
    if (contains(secondary, a.coordinate)) out.removedForces.push_back(a.name);
}

/// The patellar tendon's mean line: the centroids of the patella-side and tibia-side points of the
/// ligaments that join only the patella and the tibia, and the wraps every such ligament uses.
struct TendonLine {
  Vec3 p_P = Vec3::Zero(), p_T = Vec3::Zero();
  std::vector<model::PathWrapSpec> wraps;
  int bundles = 0;
};

TendonLine patellarTendon(const ModelSpec& spec, const std::string& patella, const std::string& tibia) {
  TendonLine t;
  int nP = 0, nT = 0;
  std::map<std::string, int> wrapUse;
  std::map<std::string, std::string> wrapMethod;
  for (const auto& l : spec.ligaments) {
    int onP = 0, onT = 0;
    Vec3 sP = Vec3::Zero(), sT = Vec3::Zero();
    for (const auto& p : l.path.points) {
      const BodyPoint b = bodyOfFrame(spec, p.frame);
      const Vec3 p_B = b.X_BF * p.location;
      if (b.body == patella) ++onP, sP += p_B;
      else if (b.body == tibia) ++onT, sT += p_B;
      else onP = onT = -1000;
    }
    if (onP <= 0 || onT <= 0) continue;
    t.p_P += sP, t.p_T += sT, nP += onP, nT += onT, ++t.bundles;
    for (const auto& w : l.path.wraps) ++wrapUse[w.wrapObject], wrapMethod[w.wrapObject] = w.method;
  }
  if (t.bundles == 0) return t;
  t.p_P /= nP;
  t.p_T /= nT;
  for (const auto& [name, n] : wrapUse)
    if (n == t.bundles) {
      model::PathWrapSpec w;
      w.wrapObject = name;
      w.method = wrapMethod[name];
      t.wraps.push_back(w);
    }
  return t;
}

/// Path lengths of the named muscles at the default pose of the coupled model `spec`.
std::vector<double> defaultLengths(const ModelSpec& spec, const std::vector<std::string>& muscles) {
  const auto m = model::compile(spec, model::CompileOptions::withoutContact());
  model::Data data(*m);
  model::applyCouplers(*m, data.q);
  model::calcPositionKinematics(*m, data);
  std::vector<double> out;
  for (const std::string& name : muscles)
    for (const auto& mu : m->muscles())
      if (mu.name == name) {
        model::PathState ps;
        ps.reserve(mu.path);
        muscle::calcPathState(*m, data, mu.path, false, ps);
        out.push_back(ps.length);
      }
  return out;
}

/// The muscles whose path ends on the patella, continued along the patellar tendon to the tibia.
void planExtensions(const ModelSpec& spec, const std::string& patella, const std::string& tibia, io::OsimKneeCoupling& out) {
  const TendonLine t = patellarTendon(spec, patella, tibia);
  if (t.bundles == 0) return;
  std::vector<std::string> names;
  for (const auto& m : spec.muscles) {
    if (bodyOfFrame(spec, m.path.points.back().frame).body != patella) continue;
    io::OsimKneeCoupling::PathExtension x;
    x.muscle = m.name;
    x.originalPoints = static_cast<int>(m.path.points.size());
    model::PathPointSpec o, i;
    o.name = m.name + "_patellar_tendon_origin";
    o.frame = patella;
    o.location = t.p_P;
    i.name = m.name + "_patellar_tendon_insertion";
    i.frame = tibia;
    i.location = t.p_T;
    x.points = {o, i};
    for (model::PathWrapSpec w : t.wraps) {
      w.rangeBegin = x.originalPoints + 1;
      w.rangeEnd = x.originalPoints + 2;
      x.wraps.push_back(w);
    }
    x.tendonSlackLength = m.parameters.tendonSlackLength;
    out.extensions.push_back(std::move(x));
    names.push_back(m.name);
  }
  if (names.empty()) return;
  // Tendon slack lengths: + what each path gains at the default pose (fibre lengths unchanged there).
  io::OsimKneeCoupling without = out;
  without.extensions.clear();
  const std::vector<double> before = defaultLengths(applyKneeCoupling(spec, without), names);
  const std::vector<double> after = defaultLengths(applyKneeCoupling(spec, out), names);
  for (size_t k = 0; k < names.size(); ++k) out.extensions[k].tendonSlackLength += after[k] - before[k];
}

/// OpenSim 4's motion type of a coordinate from the axes that use it (io/osim.cpp's rule).
model::MotionType derivedMotionType(const JointSpec& j, const std::string& c) {
  int mt = -1;  // -1 undefined, 0 rotational, 1 translational, 2 coupled
  for (int i = 0; i < 6; ++i) {
    const auto& ax = j.axes[static_cast<size_t>(i)];
    if (!contains(ax.coordinates, c)) continue;
    const auto& f = ax.function;
    const bool pure = f.kind == FunctionSpec::Kind::Linear && f.coefficients.size() == 2 && std::abs(f.coefficients[0]) == 1.0;
    if (pure) mt = i < 3 ? 0 : 1;
    else if (mt < 0) mt = 2;
  }
  return mt == 1 ? model::MotionType::Translational : mt == 2 ? model::MotionType::Coupled : model::MotionType::Rotational;
}

template <class T>
void eraseNamed(std::vector<T>& v, const std::vector<std::string>& names) {
  v.erase(std::remove_if(v.begin(), v.end(), [&](const T& x) { return contains(names, x.name); }), v.end());
}

}  // namespace

FunctionSpec composeLinear(const FunctionSpec& f, double a, double b, const std::string& what) {
  FunctionSpec g = f;
  switch (f.kind) {
    case FunctionSpec::Kind::Constant: g.value = a * f.value + b; break;
    case FunctionSpec::Kind::Linear: g.coefficients = {a * f.coefficients[0], a * f.coefficients[1] + b}; break;
    case FunctionSpec::Kind::Polynomial:
      for (double& c : g.coefficients) c *= a;
      g.coefficients.back() += b;
      break;
    case FunctionSpec::Kind::SimmSpline:
    case FunctionSpec::Kind::PiecewiseLinear:
      for (double& y : g.y) y = a * y + b;
      break;
    case FunctionSpec::Kind::Multiplier: return composeLinear(*f.inner, a * f.scale, b, what);
    case FunctionSpec::Kind::GCVSpline:
      if (a != 1.0 || b != 0.0) throw InputError(inputMessage(what, "GCVSpline", "a SimmSpline (a GCVSpline is composed only with 1·q + 0)"));
      break;
  }
  return g;
}

io::OsimKneeCoupling planKneeCoupling(const ModelSpec& spec, const std::vector<io::NamedFunction>& functions,
                                      const std::string& functionsFile, const KneeCouplingOptions& o) {
  io::OsimKneeCoupling out;
  out.flexion = o.flexion;
  const JointSpec& knee = findKnee(spec, functions, functionsFile, out.flexion);
  const JointSpec* patella = findPatella(spec, knee, functions, o.patellaJoint);
  out.kneeJoint = knee.name;
  std::vector<const JointSpec*> joints{&knee};
  if (patella) joints.push_back(patella), out.patellaJoint = patella->name;
  const auto fns = secondaryFunctions(joints, out.flexion, functions, functionsFile);
  for (const auto& [c, f] : fns) out.removedCoordinates.push_back(c);
  checkNoOtherUse(spec, out.removedCoordinates);

  // The patella's coordinate, held equal to flexion.
  if (patella) {
    const model::CoordinateSpec& flex = *findCoordinate(spec, out.flexion);
    model::CoordinateSpec beta;
    beta.name = o.patellaCoordinate.empty() ? out.flexion + "_beta" : o.patellaCoordinate;
    if (findCoordinate(spec, beta.name) && !contains(out.removedCoordinates, beta.name))
      throw InputError(inputMessage(spec.file, "JointSet", fmt::format("no coordinate named '{}' (the patella coordinate to add)", beta.name)));
    beta.joint = patella->name;
    beta.defaultValue = flex.defaultValue;
    beta.rangeMin = flex.rangeMin;
    beta.rangeMax = flex.rangeMax;
    out.patellaCoordinate = beta;
    model::CouplerConstraintSpec k;
    k.name = fmt::format("{}_{}_con", patella->name, out.flexion);
    k.independentCoordinates = {out.flexion};
    k.dependentCoordinate = beta.name;
    k.function = FunctionSpec::linear(1.0, 0.0);
    out.coupler = k;
  }
  for (const std::string& c : o.lock) {
    if (!findCoordinate(spec, c))
      throw InputError(inputMessage(spec.file, "JointSet", fmt::format("a coordinate '{}' (to lock)", c)));
    if (contains(out.removedCoordinates, c) || c == out.flexion)
      throw InputError(inputMessage(spec.file, "--lock " + c, "a coordinate other than the knee's (the coupling removes or keeps those)"));
    out.lockedCoordinates.push_back(c);
  }
  planAxes(spec, joints, out.flexion, fns, out.patellaCoordinate ? out.patellaCoordinate->name : std::string(), out);
  planRemovedForces(spec, joints, out.removedCoordinates, out);
  if (patella && o.patellarTendon)
    planExtensions(spec, bodyOfFrame(spec, patella->childFrame).body, bodyOfFrame(spec, knee.childFrame).body, out);
  return out;
}

ModelSpec applyKneeCoupling(const ModelSpec& spec, const io::OsimKneeCoupling& k) {
  ModelSpec s = spec;
  // Coordinates: the patella's replaces the first removed one of its joint, in file order.
  std::vector<model::CoordinateSpec> coordinates;
  bool added = false;
  for (const auto& c : s.coordinates) {
    if (!contains(k.removedCoordinates, c.name)) coordinates.push_back(c);
    else if (k.patellaCoordinate && c.joint == k.patellaJoint && !added) coordinates.push_back(*k.patellaCoordinate), added = true;
  }
  s.coordinates = std::move(coordinates);
  for (auto& c : s.coordinates)
    if (contains(k.lockedCoordinates, c.name)) c.locked = true;
  for (JointSpec& j : s.joints) {
    j.coordinates.erase(std::remove_if(j.coordinates.begin(), j.coordinates.end(), [&](const std::string& c) { return contains(k.removedCoordinates, c); }),
                        j.coordinates.end());
    if (k.patellaCoordinate && j.name == k.patellaJoint) j.coordinates.push_back(k.patellaCoordinate->name);
    for (const auto& a : k.axes)
      if (a.joint == j.name) j.axes[static_cast<size_t>(a.index)] = {{a.coordinate}, j.axes[static_cast<size_t>(a.index)].axis, a.function};
  }
  for (auto& c : s.coordinates)
    if (c.name == (k.patellaCoordinate ? k.patellaCoordinate->name : std::string()))
      for (const JointSpec& j : s.joints)
        if (j.name == k.patellaJoint) c.motionType = derivedMotionType(j, c.name), c.opensim4MotionType = c.motionType;
  if (k.coupler) s.couplers.push_back(*k.coupler);
  // Forces and meshes.
  eraseNamed(s.ligaments, k.removedForces);
  eraseNamed(s.contacts, k.removedForces);
  eraseNamed(s.springs, k.removedForces);
  eraseNamed(s.actuators, k.removedForces);
  eraseNamed(s.contactMeshes, k.removedContactMeshes);
  // Extended paths.
  for (const auto& x : k.extensions)
    for (auto& m : s.muscles)
      if (m.name == x.muscle) {
        for (auto& w : m.path.wraps)
          if (w.rangeBegin < 0 && w.rangeEnd < 0) w.rangeBegin = 1, w.rangeEnd = x.originalPoints;
        m.path.points.insert(m.path.points.end(), x.points.begin(), x.points.end());
        m.path.wraps.insert(m.path.wraps.end(), x.wraps.begin(), x.wraps.end());
        m.parameters.tendonSlackLength = x.tendonSlackLength;
      }
  return s;
}

}  // namespace myoknee::mechanics
