#include "myoknee/mechanics/inverse_dynamics.h"

#include "myoknee/mechanics/kinematics.h"
#include "myoknee/model/tree_dynamics.h"
#include "myoknee/muscle/path.h"
#include "myoknee/tissue/blankevoort_ligament.h"
#include "myoknee/tissue/contact_stage.h"

namespace myoknee::mechanics {

void calcInverseDynamics(const Model& model, Data& data, const std::vector<BodyLoad>& loads,
                         const InverseDynamicsOptions& options) {
  calcVelocityKinematics(model, data);
  const auto& matter = model.matter();
  const auto& coords = model.coordinates();
  data.bodyForces.setToZero();
  data.mobilityForces.setToZero();

  // Gravity: m g at each body's centre of mass.
  if (options.gravity) {
    for (size_t b = 1; b < model.bodies().size(); ++b) {
      const auto& body = model.bodies()[b];
      if (body.mass == 0) continue;
      matter.addInStationForce(data.state, body.mobod, body.massCenter, body.mass * model.gravity(), data.bodyForces);
    }
  }
  // Springs on coordinates.
  if (options.springs) {
    for (const auto& s : model.springs()) {
      const int c = s.coordinate.value;
      const double f = -s.stiffness * (data.q[c] - s.restLength) - s.viscosity * data.qdot[c];
      data.mobilityForces[coords[c].q] += f;
    }
  }
  // Ligament bundles: path tension from the Blankevoort curve.
  if (options.ligaments) {
    for (const auto& lig : model.ligaments()) {
      muscle::calcPathState(model, data, lig.path, true, data.pathState);
      const auto f = tissue::calcBlankevoortForce(lig.parameters, data.pathState.length, data.pathState.lengtheningSpeed);
      muscle::addInPathTension(model, data, lig.path, data.pathState, f.total, data.bodyForces, data.mobilityForces);
    }
  }
  // Articular contact at the prescribed poses.
  if (options.contacts && !model.contacts().empty()) {
    tissue::calcContacts(model, data);
    tissue::addInContactForces(model, data, data.bodyForces);
  }
  // External loads.
  for (const auto& l : loads) {
    const auto mobod = model.body(l.body).mobod;
    matter.addInStationForce(data.state, mobod, l.p_BP, l.force_G, data.bodyForces);
    matter.addInBodyTorque(data.state, mobod, l.torque_G, data.bodyForces);
  }

  for (size_t i = 0; i < coords.size(); ++i) data.knownUdot[coords[i].q] = data.qddot[static_cast<Eigen::Index>(i)];
  model::calcResidualForce(matter, data.state, data.mobilityForces, data.bodyForces, data.knownUdot, data.tree, data.residual);
  for (size_t i = 0; i < coords.size(); ++i) data.tau[static_cast<Eigen::Index>(i)] = data.residual[coords[i].q];
}

}  // namespace myoknee::mechanics
