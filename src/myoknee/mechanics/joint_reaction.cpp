#include "myoknee/mechanics/joint_reaction.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/muscle/path.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace myoknee::mechanics {

namespace {

using SimTK::SpatialVec;
using SimTK::Vec3;

/// The body a frame or body name sits on (frames chain to a body through their parents).
std::string bodyOfFrame(const model::ModelSpec& spec, std::string name) {
  for (size_t guard = 0; guard <= spec.frames.size(); ++guard) {
    const auto it = std::find_if(spec.frames.begin(), spec.frames.end(), [&](const model::FrameSpec& f) { return f.name == name; });
    if (it == spec.frames.end()) return name;
    name = it->parent;
  }
  return name;
}

const char* const kComponents[9] = {"fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"};

}  // namespace

ReactionFrame parseReactionFrame(const std::string& text) {
  if (text == "child") return ReactionFrame::Child;
  if (text == "parent") return ReactionFrame::Parent;
  if (text == "ground") return ReactionFrame::Ground;
  throw InputError(fmt::format("frame '{}': expected child, parent or ground", text));
}

std::vector<ReactionJoint> findReactionJoints(const Model& model, const std::vector<std::string>& names,
                                              const std::string& context) {
  const auto& spec = model.spec();
  std::vector<const model::JointSpec*> chosen;
  if (names.empty()) {
    for (const auto& j : spec.joints) chosen.push_back(&j);
  } else {
    for (const auto& n : names) {
      const auto it = std::find_if(spec.joints.begin(), spec.joints.end(), [&](const model::JointSpec& j) { return j.name == n; });
      if (it == spec.joints.end()) {
        std::string known;
        for (const auto& j : spec.joints) known += (known.empty() ? "" : ", ") + j.name;
        throw InputError(inputMessage(context, "", fmt::format("unknown joint '{}' (the model's joints: {})", n, known)));
      }
      chosen.push_back(&*it);
    }
  }
  std::vector<ReactionJoint> out;
  for (const auto* j : chosen) {
    ReactionJoint r;
    r.name = j->name;
    r.child = model.requireBody(bodyOfFrame(spec, j->childFrame), context);
    r.mobod = model.body(r.child).mobod;
    const auto parentMobod = model.matter().getMobilizedBody(r.mobod).getParentMobilizedBody().getMobilizedBodyIndex();
    for (size_t b = 0; b < model.bodies().size(); ++b)
      if (model.bodies()[b].mobod == parentMobod) r.parent = model::BodyId{static_cast<int>(b)};
    out.push_back(r);
  }
  return out;
}

JointReactionWorkspace::JointReactionWorkspace(const Model& model) {
  const int nb = model.matter().getNumBodies();
  A_GB.resize(nb);
  F_GB.resize(nb);
  bodyOfMobod.assign(static_cast<size_t>(nb), model::BodyId{0});
  for (size_t b = 0; b < model.bodies().size(); ++b)
    if (model.bodies()[b].mobod.isValid()) bodyOfMobod[model.bodies()[b].mobod] = model::BodyId{static_cast<int>(b)};
  for (const auto& a : model.actuators()) actuatorQ.push_back(static_cast<int>(model.coordinate(a.coordinate).q));
}

void calcJointReactions(const Model& model, Data& data, const std::vector<BodyLoad>& loads,
                        const AppliedActuation& actuation, const InverseDynamicsOptions& options,
                        const std::vector<ReactionJoint>& joints, ReactionFrame frame,
                        JointReactionWorkspace& ws, std::vector<JointReaction>& out) {
  // Gravity, springs, ligaments and external loads, the state realized to Velocity, data.knownUdot.
  calcInverseDynamics(model, data, loads, options);
  const auto& matter = model.matter();
  const SimTK::State& s = data.state;

  // Muscle path tensions and actuator generalized forces.
  if (actuation.muscleTension) {
    const auto& muscles = model.muscles();
    for (size_t j = 0; j < muscles.size(); ++j) {
      const double t = (*actuation.muscleTension)[static_cast<Eigen::Index>(j)];
      if (t == 0) continue;
      muscle::calcPathState(model, data, muscles[j].path, false, data.pathState);
      muscle::addInPathTension(model, data, muscles[j].path, data.pathState, t, data.bodyForces, data.mobilityForces);
    }
  }
  if (actuation.actuatorForce)
    for (size_t a = 0; a < ws.actuatorQ.size(); ++a)
      data.mobilityForces[ws.actuatorQ[a]] += (*actuation.actuatorForce)[static_cast<Eigen::Index>(a)];

  // What the applied forces leave unexplained: constraint forces on dependent and locked
  // coordinates, and the mismatch on the unconstrained ones (reported, couplers folded).
  model::calcResidualForce(matter, s, data.mobilityForces, data.bodyForces, data.knownUdot, data.tree, data.residual);
  const auto& coords = model.coordinates();
  ws.maxResidual = 0;
  ws.maxResidualCoordinate = -1;
  for (size_t c = 0; c < coords.size(); ++c) {
    if (coords[c].locked || coords[c].dependent) continue;
    double r = data.residual[coords[c].q];
    for (const auto& cp : model.couplers())
      if (cp.independent.value == static_cast<int>(c))
        r += data.residual[model.coordinate(cp.dependent).q] * cp.scale * cp.function->calc(data.q[static_cast<Eigen::Index>(c)], 1);
    if (std::abs(r) > ws.maxResidual) ws.maxResidual = std::abs(r), ws.maxResidualCoordinate = static_cast<int>(c);
  }

  // Body accelerations, then the force balance of each body from the tips to the base
  // (a child's mobilized body index is larger than its parent's).
  matter.calcBodyAccelerationFromUDot(s, data.knownUdot, ws.A_GB);
  const int nb = matter.getNumBodies();
  for (int i = 0; i < nb; ++i) ws.F_GB[i] = SpatialVec(Vec3(0), Vec3(0));
  for (int i = nb - 1; i >= 1; --i) {
    const SimTK::MobilizedBodyIndex mbx(i);
    const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(mbx);
    const SimTK::MassProperties& mp = mobod.getBodyMassProperties(s);
    const SimTK::Rotation& R_GB = mobod.getBodyRotation(s);
    const Vec3 w = ~R_GB * mobod.getBodyAngularVelocity(s);
    const Vec3 alpha = ~R_GB * ws.A_GB[i][0];
    const Vec3 a = ~R_GB * ws.A_GB[i][1];
    const double m = mp.getMass();
    const Vec3 c = mp.getMassCenter();
    const SimTK::Inertia I = mp.getInertia();  // about Bo, in B
    const Vec3 moment = I * alpha + w % (I * w) + m * (c % a);
    const Vec3 force = m * (a + alpha % c + w % (w % c));
    SpatialVec F = SpatialVec(R_GB * moment, R_GB * force) - data.bodyForces[i] + ws.F_GB[i];
    ws.F_GB[i] = F;
    // The child's reaction acts, reversed, on the parent: add it (F on the child) to the parent's
    // sum, shifted to the parent's origin.
    const SimTK::MobilizedBody& parent = mobod.getParentMobilizedBody();
    const Vec3 p_PoBo = mobod.getBodyOriginLocation(s) - parent.getBodyOriginLocation(s);
    ws.F_GB[parent.getMobilizedBodyIndex()] += SpatialVec(F[0] + p_PoBo % F[1], F[1]);
  }

  // At Mo, in the chosen frame.
  for (size_t k = 0; k < joints.size(); ++k) {
    const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(joints[k].mobod);
    const SimTK::Transform& X_GB = mobod.getBodyTransform(s);
    const Vec3& p_BM = mobod.getOutboardFrame(s).p();
    const Vec3 p_GM = X_GB * p_BM;
    const SpatialVec& F = ws.F_GB[joints[k].mobod];
    const Vec3 m_M = F[0] + (X_GB.p() - p_GM) % F[1];
    SimTK::Transform X_GE;  // the expressed-in frame
    if (frame == ReactionFrame::Child) X_GE = X_GB;
    else if (frame == ReactionFrame::Parent) X_GE = mobod.getParentMobilizedBody().getBodyTransform(s);
    out[k].force = ~X_GE.R() * F[1];
    out[k].moment = ~X_GE.R() * m_M;
    out[k].point = ~X_GE * p_GM;
  }
}

JointReactionTrialResult runJointReactionTrial(const Model& model, const Table& coordinates,
                                               const ExternalLoadSet* loads, const Table& forces,
                                               const JointReactionTrialSettings& settings) {
  JointReactionTrialResult r;
  r.joints = findReactionJoints(model, settings.joints, model.spec().file);
  if (forces.time.empty()) throw InputError(inputMessage(forces.source, "", "a force table with at least one row"));
  if (coordinates.time.empty()) throw InputError(inputMessage(coordinates.source, "", "a coordinate table with at least one row"));

  // Columns of the muscles (required) and actuators (optional).
  const auto& muscles = model.muscles();
  std::vector<int> muscleCol(muscles.size(), -1);
  std::string missing;
  for (size_t j = 0; j < muscles.size(); ++j) {
    muscleCol[j] = forces.column(muscles[j].name);
    if (muscleCol[j] < 0 && muscles[j].appliesForce) missing += (missing.empty() ? "" : ", ") + muscles[j].name;
  }
  if (settings.missingMusclesAreZero) {
    for (size_t j = 0; j < muscles.size(); ++j)
      if (muscleCol[j] < 0 && muscles[j].appliesForce) r.musclesNotGiven.push_back(muscles[j].name);
  } else if (!missing.empty())
    throw InputError(inputMessage(forces.source, "", fmt::format("a force column for every muscle of the model; missing: {}", missing)));
  const auto& actuators = model.actuators();
  std::vector<int> actuatorCol(actuators.size(), -1);
  for (size_t a = 0; a < actuators.size(); ++a) {
    actuatorCol[a] = forces.column(actuators[a].name);
    if (actuatorCol[a] < 0) r.actuatorsNotGiven.push_back(actuators[a].name);
  }

  // Kinematics at the times of the force table, which must lie within the coordinates (and loads).
  const double t0 = coordinates.time.front(), t1 = coordinates.time.back();
  const double slack = coordinates.time.size() > 1 ? 0.5 * (coordinates.time[1] - coordinates.time[0]) : 1e-6;
  if (forces.time.front() < t0 - slack || forces.time.back() > t1 + slack)
    throw InputError(inputMessage(forces.source, "",
        fmt::format("times within the coordinates' {}–{} s; the forces cover {}–{} s", t0, t1, forces.time.front(), forces.time.back())));
  TrialSettings ts = settings.trial;
  ts.times = forces.time;
  ts.inverseDynamics = ts.musclePaths = false;
  const Trial k = prepareTrial(model, coordinates, loads, nullptr, ts);
  if (loads && (k.time.front() < loads->startTime() - slack || k.time.back() > loads->endTime() + slack))
    throw InputError(inputMessage(loads->file(), "",
        fmt::format("external loads cover {}–{} s, but the forces need {}–{} s", loads->startTime(), loads->endTime(),
                    k.time.front(), k.time.back())));

  // Output table.
  r.loads.name = "Joint Reaction Loads";
  r.loads.inDegrees = false;
  r.loads.time = forces.time;
  for (const auto& j : r.joints) {
    const std::string child = model.body(j.child).name;
    const std::string in = settings.frame == ReactionFrame::Child    ? child
                           : settings.frame == ReactionFrame::Parent ? model.body(j.parent).name
                                                                     : std::string("ground");
    for (const char* c : kComponents) r.loads.labels.push_back(fmt::format("{}_on_{}_in_{}_{}", j.name, child, in, c));
  }
  const Eigen::Index nf = static_cast<Eigen::Index>(k.time.size());
  r.loads.data.resize(nf, static_cast<Eigen::Index>(r.loads.labels.size()));
  r.maxResidual.resize(k.time.size());
  r.maxResidualCoordinate.resize(k.time.size());

  model::Data data(model);
  JointReactionWorkspace ws(model);
  std::vector<JointReaction> out(r.joints.size());
  std::vector<BodyLoad> bodyLoads;
  bodyLoads.reserve(loads ? loads->size() : 0);
  Eigen::VectorXd tension = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(muscles.size()));
  Eigen::VectorXd actuator = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(actuators.size()));
  const AppliedActuation actuation{&tension, &actuator};
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (size_t j = 0; j < muscles.size(); ++j) tension[static_cast<Eigen::Index>(j)] = muscleCol[j] < 0 ? 0.0 : forces.data(f, muscleCol[j]);
    for (size_t a = 0; a < actuators.size(); ++a) actuator[static_cast<Eigen::Index>(a)] = actuatorCol[a] < 0 ? 0.0 : forces.data(f, actuatorCol[a]);
    data.q = k.q.row(f).transpose();
    data.qdot = k.qdot.row(f).transpose();
    data.qddot = k.qddot.row(f).transpose();
    bodyLoads.clear();
    if (loads) {
      calcPositionKinematics(model, data);
      loads->calcLoads(model, data, k.time[static_cast<size_t>(f)], bodyLoads);
    }
    calcJointReactions(model, data, bodyLoads, actuation, settings.trial.forces, r.joints, settings.frame, ws, out);
    r.maxResidual[static_cast<size_t>(f)] = ws.maxResidual;
    r.maxResidualCoordinate[static_cast<size_t>(f)] = ws.maxResidualCoordinate;
    for (size_t j = 0; j < out.size(); ++j)
      for (int c = 0; c < 3; ++c) {
        const Eigen::Index base = static_cast<Eigen::Index>(9 * j);
        r.loads.data(f, base + c) = out[j].force[c];
        r.loads.data(f, base + 3 + c) = out[j].moment[c];
        r.loads.data(f, base + 6 + c) = out[j].point[c];
      }
  }
  return r;
}

}  // namespace myoknee::mechanics
