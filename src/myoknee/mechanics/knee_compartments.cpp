#include "myoknee/mechanics/knee_compartments.h"

#include "myoknee/error.h"
#include "myoknee/mechanics/joint_reaction.h"
#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/model.h"

#include <fmt/format.h>

#include <utility>
#include <vector>

namespace myoknee::mechanics {

KneeContactForces calcKneeCompartmentForces(const SimTK::Vec3& force_T, const SimTK::Vec3& moment_T,
                                            const KneeCompartmentGeometry& g) {
  const double lateralSign = g.side == KneeSide::Right ? 1.0 : -1.0;
  const double zl = lateralSign * g.lateralDistance;
  const double zm = -lateralSign * g.medialDistance;
  KneeContactForces out;
  out.total = force_T.norm();
  out.compressive = -force_T[1];
  out.medial = (moment_T[0] - zl * out.compressive) / (zm - zl);
  out.lateral = out.compressive - out.medial;
  return out;
}

KneeCompartmentGeometry kneeGeometryOf(const Model& model, const ReactionJoint& joint, const KneeCompartmentGeometry& base) {
  const std::string& child = model.body(joint.child).name;
  KneeCompartmentGeometry g = base;
  if (const auto side = model::sideOfName(child)) g.side = *side;
  else throw InputError(fmt::format("joint '{}': cannot tell the side of its child body '{}' (expected a name ending _l or _r)",
                                    joint.name, child));
  return g;
}

KneeCompartmentMap calcKneeCompartmentMap(const Model& model, const Trial& trial, const std::string& kneeJoint,
                                          const KneeCompartmentGeometry& base, const InverseDynamicsOptions& options) {
  const std::vector<ReactionJoint> joints = findReactionJoints(model, {kneeJoint}, model.spec().file);
  const KneeCompartmentGeometry g = kneeGeometryOf(model, joints.front(), base);
  const Eigen::Index nf = trial.frames(), nm = static_cast<Eigen::Index>(model.muscles().size());
  KneeCompartmentMap map;
  map.medialOffset.resize(nf);
  map.lateralOffset.resize(nf);
  map.medialGain.resize(nf, nm);
  map.lateralGain.resize(nf, nm);
  model::Data data(model);
  JointReactionWorkspace ws(model);
  std::vector<JointReaction> out(1);
  std::vector<BodyLoad> loads;
  Eigen::VectorXd tension = Eigen::VectorXd::Zero(nm);
  const AppliedActuation actuation{&tension, nullptr};
  constexpr double kUnit = 1000;  // N: a tension of gait size, so the differences keep their digits
  for (Eigen::Index f = 0; f < nf; ++f) {
    data.q = trial.q.row(f).transpose();
    data.qdot = trial.qdot.row(f).transpose();
    data.qddot = trial.qddot.row(f).transpose();
    loads.clear();
    if (trial.loads) {
      calcPositionKinematics(model, data);
      trial.loads->calcLoads(model, data, trial.time[static_cast<size_t>(f)], loads);
    }
    auto split = [&]() {
      calcJointReactions(model, data, loads, actuation, options, joints, ReactionFrame::Child, ws, out);
      return calcKneeCompartmentForces(out[0].force, out[0].moment, g);
    };
    tension.setZero();
    const KneeContactForces zero = split();
    map.medialOffset[f] = zero.medial;
    map.lateralOffset[f] = zero.lateral;
    for (Eigen::Index j = 0; j < nm; ++j) {
      tension[j] = kUnit;
      const KneeContactForces c = split();
      tension[j] = 0;
      map.medialGain(f, j) = (c.medial - zero.medial) / kUnit;
      map.lateralGain(f, j) = (c.lateral - zero.lateral) / kUnit;
    }
  }
  return map;
}

Table kneeContactTable(const Model& model, const JointReactionTrialResult& r, const KneeCompartmentGeometry& base,
                       double bodyWeight) {
  Table t;
  t.name = "Knee Contact Forces";
  t.time = r.loads.time;
  std::vector<std::pair<size_t, KneeCompartmentGeometry>> knees;
  for (size_t j = 0; j < r.joints.size(); ++j) {
    knees.emplace_back(j, kneeGeometryOf(model, r.joints[j], base));
    for (const char* unit : {"", "_BW"})
      for (const char* c : {"F_total", "F_compressive", "F_medial", "F_lateral"})
        t.labels.push_back(fmt::format("{}_{}{}", r.joints[j].name, c, unit));
  }
  t.data.resize(r.loads.rows(), static_cast<Eigen::Index>(t.labels.size()));
  for (Eigen::Index f = 0; f < r.loads.rows(); ++f)
    for (size_t k = 0; k < knees.size(); ++k) {
      const Eigen::Index base9 = static_cast<Eigen::Index>(9 * knees[k].first);
      const SimTK::Vec3 force(r.loads.data(f, base9), r.loads.data(f, base9 + 1), r.loads.data(f, base9 + 2));
      const SimTK::Vec3 moment(r.loads.data(f, base9 + 3), r.loads.data(f, base9 + 4), r.loads.data(f, base9 + 5));
      const auto c = calcKneeCompartmentForces(force, moment, knees[k].second);
      const double v[4] = {c.total, c.compressive, c.medial, c.lateral};
      for (int i = 0; i < 4; ++i) {
        t.data(f, static_cast<Eigen::Index>(8 * k + i)) = v[i];
        t.data(f, static_cast<Eigen::Index>(8 * k + 4 + i)) = v[i] / bodyWeight;
      }
    }
  return t;
}

}  // namespace myoknee::mechanics
