#include "myoknee/mechanics/passive_flexion.h"

#include "myoknee/bounds.h"

#include "myoknee/error.h"
#include "myoknee/units.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

namespace myoknee::mechanics {
namespace {

constexpr int kContactColumnsPerPair = 12;

std::vector<double> stepTimes(const PassiveFlexionResult& r) {
  std::vector<double> t(r.steps.size());
  for (size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i);
  return t;
}

}  // namespace

bool PassiveFlexionResult::allConverged() const {
  for (const auto& s : steps)
    if (!s.report.converged()) return false;
  return true;
}

PassiveFlexionResult runPassiveFlexion(const Model& model, Data& data, const PassiveFlexionOptions& options,
                                       const std::function<void(int, int, const PassiveFlexionStep&)>& progress) {
  PassiveFlexionOptions o = options;
  if (!o.side) o.side = model::twelveDofKneeSide(model);
  if (o.flexionCoordinate.empty()) o.flexionCoordinate = model::onSide("knee_flex", *o.side);
  if (o.equilibrium.secondary.empty()) o.equilibrium.secondary = kneeSecondaryCoordinates(model, *o.side);
  const model::CoordinateId flex = model.requireCoordinate(o.flexionCoordinate, "passive flexion");
  if (!(o.step > 0) || !std::isfinite(o.start) || !std::isfinite(o.end) || o.end < o.start)
    throw InputError(inputMessage("passive flexion", "start/end/step",
                                  fmt::format("start ≤ end and step > 0 (got {}, {}, {})", o.start, o.end, o.step)));
  const bool rotational = model.coordinate(flex).motionType == model::MotionType::Rotational;
  const double unit = rotational ? kDegToRad : 1.0;
  const int n = static_cast<int>(boundedStepCount(o.start, o.end, o.step, "passive flexion step"));  // before any allocation

  EquilibriumWorkspace ws(model, o.equilibrium);
  PassiveFlexionResult r;
  r.flexion = flex;
  r.secondary = ws.residual.secondary;
  const Eigen::Index ns = static_cast<Eigen::Index>(r.secondary.size());
  const Eigen::Index nl = static_cast<Eigen::Index>(model.ligaments().size());
  const Eigen::Index np = static_cast<Eigen::Index>(model.contacts().size());
  r.secondaryValues.resize(n, ns);
  r.ligamentForces.resize(n, nl);
  r.contactForces.resize(n, np * kContactColumnsPerPair);
  r.steps.resize(static_cast<size_t>(n));

  EquilibriumLoads loads;
  loads.defaultActivation = o.activation;
  loads.passiveMuscleForce = o.passiveMuscleForce;
  data.qdot.setZero();
  data.qddot.setZero();
  Eigen::VectorXd lig(nl);
  for (int i = 0; i < n; ++i) {
    PassiveFlexionStep& st = r.steps[static_cast<size_t>(i)];
    st.flexion = (o.start + i * o.step) * unit;
    data.q[flex.value] = st.flexion;
    const auto t0 = std::chrono::steady_clock::now();
    st.report = solveKneeEquilibrium(model, data, loads, o.equilibrium, ws);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (Eigen::Index j = 0; j < ns; ++j) r.secondaryValues(i, j) = data.q[r.secondary[static_cast<size_t>(j)].value];
    calcLigamentTensions(model, data, false, lig);
    r.ligamentForces.row(i) = lig.transpose();
    for (Eigen::Index k = 0; k < np; ++k) {
      const tissue::ContactPairState& s = data.contacts[static_cast<size_t>(k)];
      Eigen::Matrix<double, kContactColumnsPerPair, 1> row;
      row << s.total.force, s.total.moment, s.regional[4].force, s.regional[5].force;
      r.contactForces.block(i, k * kContactColumnsPerPair, 1, kContactColumnsPerPair) = row.transpose();
    }
    if (progress) progress(i, n, st);
  }
  return r;
}

Table secondaryKinematicsTable(const Model& model, const PassiveFlexionResult& r, const PassiveFlexionOptions& o) {
  Table t;
  t.name = "Passive flexion secondary kinematics (myoknee passive-flexion)";
  t.inDegrees = true;
  t.time = stepTimes(r);
  const model::CoordinateId flex = r.flexion;
  t.labels.push_back(model.coordinate(flex).name);
  for (const auto& c : r.secondary) t.labels.push_back(model.coordinate(c).name);
  const Eigen::Index n = static_cast<Eigen::Index>(r.steps.size());
  t.data.resize(n, static_cast<Eigen::Index>(t.labels.size()));
  auto deg = [&](model::CoordinateId c) {
    return model.coordinate(c).motionType == model::MotionType::Rotational ? kRadToDeg : 1.0;
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    t.data(i, 0) = r.steps[static_cast<size_t>(i)].flexion * deg(flex);
    for (size_t j = 0; j < r.secondary.size(); ++j)
      t.data(i, static_cast<Eigen::Index>(j + 1)) = r.secondaryValues(i, static_cast<Eigen::Index>(j)) * deg(r.secondary[j]);
  }
  t.comments = {"time = step index; rotations in degrees, translations in m; see the status file for convergence"};
  return t;
}

Table ligamentForceTable(const Model& model, const PassiveFlexionResult& r) {
  Table t;
  t.name = "Passive flexion ligament forces (myoknee passive-flexion)";
  t.time = stepTimes(r);
  for (const auto& l : model.ligaments()) t.labels.push_back(l.name + ".force_total");
  t.data = r.ligamentForces;
  t.comments = {"time = step index; N, quasi-static (no damping)"};
  return t;
}

Table contactForceTable(const Model& model, const PassiveFlexionResult& r) {
  Table t;
  t.name = "Passive flexion contact forces (myoknee passive-flexion)";
  t.time = stepTimes(r);
  for (const auto& c : model.contacts()) {
    const std::string base = c.parameters.name + "." + model.contactMeshes()[c.castingMesh].mesh.name;
    for (const char* q : {"total.contact_force_", "total.contact_moment_"})
      for (const char* a : {"x", "y", "z"}) t.labels.push_back(base + "." + q + a);
    for (const char* region : {"4", "5"})
      for (const char* a : {"x", "y", "z"}) t.labels.push_back(base + ".regional.contact_force_" + a + "_" + region);
  }
  t.data = r.contactForces;
  t.comments = {"time = step index; N, N·m; on the casting body, in the casting mesh frame, moments about its origin; "
                "regions 4 (−z) and 5 (+z) of the casting mesh frame: medial and lateral of a right knee when that frame is "
                "aligned with the tibia's (DM's tibia_implant is turned by π about y: there 5 is medial)"};
  return t;
}

Table passiveFlexionStatusTable(const PassiveFlexionResult& r, bool withSeconds) {
  Table t;
  t.name = "Passive flexion status (myoknee passive-flexion)";
  t.time = stepTimes(r);
  t.labels = {"flexion_deg",      "converged",          "status",           "newton_iterations", "settle_steps",
              "residual_evaluations", "residual_norm", "max_force_residual", "max_moment_residual", "seconds"};
  const Eigen::Index n = static_cast<Eigen::Index>(r.steps.size());
  t.data.resize(n, static_cast<Eigen::Index>(t.labels.size()));
  for (Eigen::Index i = 0; i < n; ++i) {
    const PassiveFlexionStep& s = r.steps[static_cast<size_t>(i)];
    const EquilibriumReport& e = s.report;
    t.data.row(i) << s.flexion * kRadToDeg, e.converged() ? 1.0 : 0.0, static_cast<double>(e.status),
        e.newtonIterations, e.settleSteps, e.residualEvaluations, e.residualNorm, e.maxForceResidual, e.maxMomentResidual,
        s.seconds;
  }
  if (!withSeconds) {  // wall time differs run to run: only on request, so that outputs are reproducible
    t.labels.pop_back();
    t.data.conservativeResize(Eigen::NoChange, t.data.cols() - 1);
  }
  t.comments = {"status: 0 converged, 1 converged_after_settle, 2 max_iterations, 3 line_search_failed, "
                "4 singular_jacobian, 5 settle_failed; residual_norm = max |r_i|/tolerance_i (≤ 1 converged)"};
  return t;
}

std::vector<io::NamedFunction> fitSecondaryFunctions(const Model& model, const PassiveFlexionResult& r) {
  std::vector<io::NamedFunction> out;
  for (size_t j = 0; j < r.secondary.size(); ++j) {
    io::NamedFunction nf;
    const model::Coordinate& c = model.coordinate(r.secondary[j]);
    nf.name = io::coordinatePath(c.joint, c.name);  // COMAK's name for it, read back by name or path
    nf.function.kind = model::FunctionSpec::Kind::SimmSpline;
    for (size_t i = 0; i < r.steps.size(); ++i) {
      if (!r.steps[i].report.converged()) continue;
      nf.function.x.push_back(r.steps[i].flexion);
      nf.function.y.push_back(r.secondaryValues(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
    }
    out.push_back(std::move(nf));
  }
  return out;
}

}  // namespace myoknee::mechanics
