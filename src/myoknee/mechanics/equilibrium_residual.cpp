#include "myoknee/mechanics/equilibrium_residual.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/tree_dynamics.h"
#include "myoknee/muscle/path.h"
#include "myoknee/tissue/blankevoort_ligament.h"
#include "myoknee/tissue/contact_stage.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>

namespace myoknee::mechanics {
namespace {

/// Muscle tendon tensions on their paths, into ws.bodyForces / ws.mobilityForces.
/// With `onlySpanning`, muscles that span no secondary coordinate are skipped (their generalized
/// force on the secondary coordinates is zero and does not change with them); with `column` ≥ 0
/// too, those that do not span secondary coordinate `column` (their generalized force on every
/// row does not change with it).
void addMuscleForces(const Model& model, Data& data, const EquilibriumLoads& loads, ResidualWorkspace& ws,
                     bool onlySpanning, int column = -1) {
  const size_t ns = ws.secondary.size();
  const auto& muscles = model.muscles();
  assert(loads.activation.size() == 0 || loads.activation.size() == static_cast<Eigen::Index>(muscles.size()));
  assert(loads.tension.size() == 0 || loads.tension.size() == static_cast<Eigen::Index>(muscles.size()));
  for (size_t j = 0; j < muscles.size(); ++j) {
    const model::Muscle& mu = muscles[j];
    const Eigen::Index jj = static_cast<Eigen::Index>(j);
    if (onlySpanning && !ws.muscleSpansSecondary[j]) continue;
    if (column >= 0 && !ws.muscleSpansColumn[j * ns + static_cast<size_t>(column)]) continue;
    if (!mu.appliesForce) {
      ws.muscleTension[jj] = 0;
      continue;
    }
    muscle::calcPathState(model, data, mu.path, true, data.pathState);
    double T;
    if (loads.tension.size() > 0) {
      T = loads.tension[jj];
    } else {
      const muscle::RigidTendonState s = muscle::rigidTendonState(ws.curves[j], ws.muscleParams[j], data.pathState.length,
                                                                  data.pathState.lengtheningSpeed);
      const double a = loads.activation.size() > 0 ? loads.activation[jj] : loads.defaultActivation;
      T = muscle::rigidTendonForce(s, a, loads.passiveMuscleForce);
    }
    ws.muscleTension[jj] = T;
    if (T != 0) muscle::addInPathTension(model, data, mu.path, data.pathState, T, ws.bodyForces, ws.mobilityForces);
  }
}

/// Pose of a contact mesh frame in ground.
SimTK::Transform meshPose_G(const Model& model, const Data& data, const model::ContactMeshOnBody& m) {
  return model.matter().getMobilizedBody(model.body(m.body).mobod).getBodyTransform(data.state) * m.X_BM;
}

/// Each pair's casting wrench ws.frozenWrench_C, held fixed in the casting mesh frame, applied to
/// the casting body at the current pose and oppositely to the target body at the same points.
void addFrozenContactForces(const Model& model, const Data& data, ResidualWorkspace& ws) {
  const auto& matter = model.matter();
  for (size_t k = 0; k < model.contacts().size(); ++k) {
    const model::Contact& c = model.contacts()[k];
    const model::ContactMeshOnBody& cm = model.contactMeshes()[c.castingMesh];
    const model::ContactMeshOnBody& tm = model.contactMeshes()[c.targetMesh];
    const auto& mobodC = matter.getMobilizedBody(model.body(cm.body).mobod);
    const auto& mobodT = matter.getMobilizedBody(model.body(tm.body).mobod);
    const SimTK::Transform X_GC = mobodC.getBodyTransform(data.state) * cm.X_BM;
    const tissue::Vector6d& w = ws.frozenWrench_C[k];
    const SimTK::Vec3 M_G = X_GC.R() * SimTK::Vec3(w[0], w[1], w[2]);
    const SimTK::Vec3 F_G = X_GC.R() * SimTK::Vec3(w[3], w[4], w[5]);
    const SimTK::Vec3 pC = X_GC.p() - mobodC.getBodyOriginLocation(data.state);
    const SimTK::Vec3 pT = X_GC.p() - mobodT.getBodyOriginLocation(data.state);
    ws.bodyForces[mobodC.getMobilizedBodyIndex()] += SimTK::SpatialVec(M_G + pC % F_G, F_G);
    ws.bodyForces[mobodT.getMobilizedBodyIndex()] += SimTK::SpatialVec(-M_G - pT % F_G, -F_G);
  }
}

/// r = Jᵀ·(body forces) + mobility forces − τ_ID on the row coordinates.
void finishResidual(const Model& model, Data& data, ResidualWorkspace& ws, Eigen::Ref<Eigen::VectorXd> r) {
  model::multiplyByJacobianTranspose(model.matter(), data.state, ws.bodyForces, data.tree, ws.generalizedForces);
  for (size_t i = 0; i < ws.rows.size(); ++i) {
    const int c = ws.rows[i].value;
    const SimTK::QIndex qi = model.coordinates()[c].q;
    r[static_cast<Eigen::Index>(i)] = ws.generalizedForces[qi] + ws.mobilityForces[qi] - data.tau[c];
  }
}

/// The forces inverse dynamics applies (the rest are added to the residual here).
InverseDynamicsOptions inverseDynamicsOptions(const ResidualOptions& options) {
  InverseDynamicsOptions ido;
  ido.gravity = options.gravity;
  ido.springs = options.springs;
  ido.ligaments = options.ligaments;
  ido.contacts = false;  // added here, frozen or with their stiffness
  return ido;
}

/// The ligaments that span secondary coordinate `column`, their tensions on their paths (with
/// damping) into ws.bodyForces / ws.mobilityForces, as inverse dynamics applies them.
void addLigamentForces(const Model& model, Data& data, ResidualWorkspace& ws, int column) {
  const size_t ns = ws.secondary.size();
  for (size_t l = 0; l < model.ligaments().size(); ++l) {
    if (!ws.ligamentSpansColumn[l * ns + static_cast<size_t>(column)]) continue;
    const model::Ligament& lig = model.ligaments()[l];
    muscle::calcPathState(model, data, lig.path, true, data.pathState);
    const auto f = tissue::calcBlankevoortForce(lig.parameters, data.pathState.length, data.pathState.lengtheningSpeed);
    muscle::addInPathTension(model, data, lig.path, data.pathState, f.total, ws.bodyForces, ws.mobilityForces);
  }
}

/// The part of the residual that is cheap to difference in secondary coordinate `column`:
/// contact wrenches frozen in C, and of the ligaments and muscles only those whose paths span that
/// coordinate. The others' generalized forces do not depend on it (a path's length, hence its
/// tension and its ∂L/∂q, is a function of the coordinates it spans), so they add nothing to the
/// column; leaving them out saves their paths and the noise of differencing them.
void calcCheapResidual(const Model& model, Data& data, const EquilibriumLoads& loads, const ResidualOptions& options,
                       ResidualWorkspace& ws, int column, Eigen::Ref<Eigen::VectorXd> r) {
  InverseDynamicsOptions ido = inverseDynamicsOptions(options);
  ido.ligaments = false;  // added below, those spanning the column
  calcInverseDynamics(model, data, loads.external, ido);
  ws.bodyForces.setToZero();
  ws.mobilityForces.setToZero();
  if (options.ligaments) addLigamentForces(model, data, ws, column);
  if (options.muscles) addMuscleForces(model, data, loads, ws, true, column);
  if (options.contact) addFrozenContactForces(model, data, ws);
  finishResidual(model, data, ws, r);
}

/// ws.relativeJacobian (and ws.relativeJacobianRows) for pair k: columns ∂(δθ, δp)/∂q of the
/// secondary (and row) coordinates, (δθ, δp) the motion of the
/// casting frame C relative to the target frame T, expressed in C. From Simbody frame Jacobians
/// of the casting body and of the target body at the point coinciding with C's origin:
/// ω_rel = ω_C − ω_T, v_rel = v_C(Co) − v_T(Co), both re-expressed in C.
void calcRelativeJacobian(const Model& model, Data& data, int k, ResidualWorkspace& ws) {
  const model::Contact& c = model.contacts()[k];
  const model::ContactMeshOnBody& cm = model.contactMeshes()[c.castingMesh];
  const model::ContactMeshOnBody& tm = model.contactMeshes()[c.targetMesh];
  const auto& matter = model.matter();
  const auto& mobodT = matter.getMobilizedBody(model.body(tm.body).mobod);
  const SimTK::Transform X_GC = meshPose_G(model, data, cm);
  model::calcFrameJacobianRow(matter, data.state, model.body(cm.body).mobod, cm.X_BM.p(), data.tree, 0, ws.frameJacobian);
  model::calcFrameJacobianRow(matter, data.state, model.body(tm.body).mobod, ~mobodT.getBodyTransform(data.state) * X_GC.p(),
                              data.tree, 1, ws.frameJacobian);
  const SimTK::Rotation R_CG = ~X_GC.R();
  const auto fill = [&](const std::vector<model::CoordinateId>& coords, Eigen::Matrix<double, 6, Eigen::Dynamic>& out) {
    for (size_t i = 0; i < coords.size(); ++i) {
      const int u = static_cast<int>(model.coordinates()[coords[i].value].q);
      const SimTK::SpatialVec& JC = ws.frameJacobian(0, u);
      const SimTK::SpatialVec& JT = ws.frameJacobian(1, u);
      const SimTK::Vec3 w = R_CG * (JC[0] - JT[0]);
      const SimTK::Vec3 v = R_CG * (JC[1] - JT[1]);
      const Eigen::Index col = static_cast<Eigen::Index>(i);
      for (int a = 0; a < 3; ++a) {
        out(a, col) = w[a];
        out(3 + a, col) = v[a];
      }
    }
  };
  fill(ws.secondary, ws.relativeJacobian);
  fill(ws.rows, ws.relativeJacobianRows);
}

}  // namespace

namespace {

std::vector<model::CoordinateId> secondaryOf(const Model& model, model::KneeSide side) {
  std::vector<model::CoordinateId> out;
  for (int i = 0; i < model.numCoordinates(); ++i) {
    const model::Coordinate& c = model.coordinates()[i];
    if (model::isKneeSecondaryCoordinate(c, side) && !c.locked) out.push_back(model::CoordinateId{i});
  }
  return out;
}

}  // namespace

std::vector<model::CoordinateId> kneeSecondaryCoordinates(const Model& model, model::KneeSide side) {
  std::vector<model::CoordinateId> out = secondaryOf(model, side);
  if (out.empty())
    throw InputError(inputMessage(model.spec().file, "JointSet",
                                  fmt::format("unlocked coordinates of joints knee_{0} or pf_{0} (model '{1}' has none)",
                                              model::sideSuffix(side), model.name())));
  return out;
}

std::vector<model::CoordinateId> defaultKneeSecondaryCoordinates(const Model& model) {
  return kneeSecondaryCoordinates(model, model::twelveDofKneeSide(model));
}

std::vector<model::CoordinateId> coordinatesByName(const Model& model, const std::vector<std::string>& names,
                                                   const std::string& context) {
  std::vector<model::CoordinateId> out;
  for (const auto& n : names) out.push_back(model.requireCoordinate(n, context));
  return out;
}

ResidualWorkspace::ResidualWorkspace(const Model& model, std::vector<model::CoordinateId> secondaryCoordinates,
                                     std::vector<model::CoordinateId> rowCoordinates)
    : secondary(std::move(secondaryCoordinates)), rows(std::move(rowCoordinates)) {
  if (rows.empty()) rows = secondary;
  const int ns = static_cast<int>(secondary.size());
  const int nr = static_cast<int>(rows.size());
  const int nu = model.defaultState().getNU();
  const int nb = model.matter().getNumBodies();
  for (const auto& s : secondary)
    translational.push_back(model.coordinate(s).motionType == model::MotionType::Translational);
  for (const model::Muscle& mu : model.muscles()) {
    curves.push_back(muscle::buildMillardCurves(mu.curveParameters, mu.name));
    const muscle::RigidTendonMuscle p = muscle::rigidTendonMuscle(mu);
    muscleParams.push_back(p);
    bool spans = false;
    for (const model::CoordinateId c : muscle::spannedCoordinates(model, mu.path))
      for (const model::CoordinateId s : secondary) spans = spans || c.value == s.value;
    muscleSpansSecondary.push_back(spans ? 1 : 0);
  }
  // Which paths span which secondary coordinate (their spanned coordinates, and those that switch
  // a conditional point), and the columns with the same paths (one base evaluation each).
  const auto spanMask = [&](const model::GeometryPath& path, std::vector<char>& mask) {
    std::vector<model::CoordinateId> spanned = muscle::spannedCoordinates(model, path);
    for (const auto& pp : path.points)
      if (pp.conditional()) spanned.push_back(pp.coordinate);
    for (const model::CoordinateId s : secondary) {
      bool spans = false;
      for (const model::CoordinateId c : spanned) spans = spans || c.value == s.value;
      mask.push_back(spans ? 1 : 0);
    }
  };
  for (const model::Muscle& mu : model.muscles()) spanMask(mu.path, muscleSpansColumn);
  for (const model::Ligament& lig : model.ligaments()) spanMask(lig.path, ligamentSpansColumn);
  const auto samePaths = [&](int a, int b) {
    for (size_t j = 0; j < model.muscles().size(); ++j)
      if (muscleSpansColumn[j * static_cast<size_t>(ns) + static_cast<size_t>(a)] != muscleSpansColumn[j * static_cast<size_t>(ns) + static_cast<size_t>(b)]) return false;
    for (size_t l = 0; l < model.ligaments().size(); ++l)
      if (ligamentSpansColumn[l * static_cast<size_t>(ns) + static_cast<size_t>(a)] != ligamentSpansColumn[l * static_cast<size_t>(ns) + static_cast<size_t>(b)]) return false;
    return true;
  };
  for (int i = 0; i < ns; ++i) {
    int g = 0;
    while (g < static_cast<int>(groupColumn.size()) && !samePaths(groupColumn[g], i)) ++g;
    if (g == static_cast<int>(groupColumn.size())) groupColumn.push_back(i);
    columnGroup.push_back(g);
  }
  r0Group = Eigen::MatrixXd::Zero(nr, static_cast<Eigen::Index>(groupColumn.size()));
  muscleTension = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.muscles().size()));
  bodyForces.resize(nb);
  contactBodyForces.resize(nb);
  mobilityForces.resize(nu);
  generalizedForces.resize(nu);
  contactGeneralizedForce.resize(nu);
  contactGeneralizedForce.setToZero();
  frozenWrench_C.assign(model.contacts().size(), tissue::Vector6d::Zero());
  frameJacobian.resize(2, nu);
  relativeJacobian = stiffnessTimesJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, ns);
  relativeJacobianRows = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, nr);
  contactStiffness = Eigen::MatrixXd::Zero(ns, ns);
  r0 = r1 = Eigen::VectorXd::Zero(nr);
  q0 = Eigen::VectorXd::Zero(ns);
}

void calcEquilibriumResidual(const Model& model, Data& data, const EquilibriumLoads& loads,
                             const ResidualOptions& options, ResidualWorkspace& ws, Eigen::Ref<Eigen::VectorXd> r,
                             bool contactStiffness) {
  calcInverseDynamics(model, data, loads.external, inverseDynamicsOptions(options));
  ws.bodyForces.setToZero();
  ws.mobilityForces.setToZero();
  if (options.muscles) addMuscleForces(model, data, loads, ws, false);
  if (options.contact && !model.contacts().empty()) {
    tissue::ContactOptions co;
    co.temporalCoherence = options.temporalCoherence;
    co.stiffness = contactStiffness;
    tissue::calcContacts(model, data, co);
    tissue::addInContactForces(model, data, ws.bodyForces);
    ws.contactBodyForces.setToZero();
    tissue::addInContactForces(model, data, ws.contactBodyForces);
    model::multiplyByJacobianTranspose(model.matter(), data.state, ws.contactBodyForces, data.tree, ws.contactGeneralizedForce);
    for (size_t k = 0; k < model.contacts().size(); ++k)
      ws.frozenWrench_C[k] << data.contacts[k].total.moment, data.contacts[k].total.force;
  }
  finishResidual(model, data, ws, r);
}

void calcEquilibriumJacobian(const Model& model, Data& data, const EquilibriumLoads& loads,
                             const ResidualOptions& options, ResidualWorkspace& ws, Eigen::Ref<Eigen::VectorXd> r,
                             Eigen::Ref<Eigen::MatrixXd> J, bool evaluated) {
  if (!evaluated) calcEquilibriumResidual(model, data, loads, options, ws, r, true);
  J.setZero();

  // Analytic contact stiffness mapped to the coordinates.
  ws.contactStiffness.setZero();
  if (options.contact)
    for (int k = 0; k < static_cast<int>(model.contacts().size()); ++k) {
      calcRelativeJacobian(model, data, k, ws);
      const tissue::Matrix6d& K = data.contacts[k].stiffness;
      ws.stiffnessTimesJacobian.noalias() = K * ws.relativeJacobian;
      J.noalias() += ws.relativeJacobianRows.transpose() * ws.stiffnessTimesJacobian;
      ws.contactStiffness.noalias() += ws.relativeJacobian.transpose() * ws.stiffnessTimesJacobian;
    }

  // Forward differences of the cheap part (contact wrenches frozen in their casting frames; of the
  // paths, those spanning the column): its base value once per group of columns with the same
  // paths (the knee's and the patella's on a 12-DoF knee), then one perturbed value per column.
  for (size_t g = 0; g < ws.groupColumn.size(); ++g)
    calcCheapResidual(model, data, loads, options, ws, ws.groupColumn[g], ws.r0Group.col(static_cast<Eigen::Index>(g)));
  const double h = options.fdStep;
  for (size_t i = 0; i < ws.secondary.size(); ++i) {
    const int c = ws.secondary[i].value;
    const double q = data.q[c], qdot = data.qdot[c];
    data.q[c] = q + h;
    data.qdot[c] = qdot + options.speedPerPosition * h;
    calcCheapResidual(model, data, loads, options, ws, static_cast<int>(i), ws.r1);
    data.q[c] = q;
    data.qdot[c] = qdot;
    J.col(static_cast<Eigen::Index>(i)) += (ws.r1 - ws.r0Group.col(ws.columnGroup[i])) / h;
  }
  // Leave the state at the unperturbed q.
  calcVelocityKinematics(model, data);
}

void calcLigamentTensions(const Model& model, Data& data, bool withDamping, Eigen::Ref<Eigen::VectorXd> force) {
  for (size_t l = 0; l < model.ligaments().size(); ++l) {
    const model::Ligament& lig = model.ligaments()[l];
    muscle::calcPathState(model, data, lig.path, withDamping, data.pathState);
    const double speed = withDamping ? data.pathState.lengtheningSpeed : 0.0;
    force[static_cast<Eigen::Index>(l)] = tissue::calcBlankevoortForce(lig.parameters, data.pathState.length, speed).total;
  }
}

}  // namespace myoknee::mechanics
