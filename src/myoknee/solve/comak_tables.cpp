#include "myoknee/solve/comak_tables.h"

#include "myoknee/io/degrees_rule.h"
#include "myoknee/units.h"

#include <algorithm>
#include <string>

namespace myoknee::solve {

Table comakConvergenceTable(const ComakResult& r) {
  Table t = makeTable("COMAK Convergence",
                      {"converged", "iterations", "max_udot_error", "max_primary_udot_error", "max_secondary_udot_error",
                       "max_residual_force", "max_residual_moment", "last_step", "status", "attempts"},
                      r.time);
  for (size_t f = 0; f < r.frames.size(); ++f) {
    const ComakFrameReport& p = r.frames[f];
    t.data.row(static_cast<Eigen::Index>(f)) << (p.converged() ? 1 : 0), p.iterations,
        std::max(p.maxPrimaryUdotError, p.maxSecondaryUdotError), p.maxPrimaryUdotError, p.maxSecondaryUdotError,
        p.maxResidualForce, p.maxResidualMoment, p.lastStep, static_cast<double>(p.status), p.attempts;
  }
  t.comments = {"udot errors in rad/s^2 (rotations) or m/s^2 (translations): M_ff^-1 times the generalized-force residual; "
                "residuals in N and N m; status " + std::string(solveStatusCodes()) + "; "
                "attempts: 1 + the retries with another proximal weight (iterations count them all)"};
  return t;
}

Table comakActuatorTable(const model::Model& model, const ComakResult& r, bool forces) {
  std::vector<std::string> labels;
  for (model::MuscleId j : r.muscles) labels.push_back("/forceset/" + model.muscle(j).name);
  for (model::ActuatorId k : r.reserves) labels.push_back("/forceset/" + model.actuator(k).name);
  Table t = makeTable(forces ? "COMAK Actuator Forces" : "COMAK Actuator Activations", labels, r.time);
  t.data = forces ? r.force : r.activation;
  return t;
}

Table comakValuesTable(const model::Model& model, const ComakResult& r) {
  std::vector<std::string> labels;
  for (const auto& c : model.coordinates()) labels.push_back(c.name);
  Table t = makeTable("COMAK Model Values", labels, r.time);
  t.inDegrees = true;
  io::markOpenSim4DegreesRule(t);
  for (int c = 0; c < model.numCoordinates(); ++c) {
    const model::Coordinate& mc = model.coordinate(model::CoordinateId{c});
    t.data.col(c) = r.q.col(c) * (io::inDegreesUnder(io::DegreesRule::OpenSim4, mc.motionType, mc.opensim4MotionType) ? kRadToDeg : 1.0);
  }
  return t;
}

}  // namespace myoknee::solve
