#include "myoknee/muscle/rigid_tendon.h"

#include "myoknee/model/model.h"

#include <algorithm>
#include <cmath>

namespace myoknee::muscle {

RigidTendonMuscle rigidTendonMuscle(const model::Muscle& m) { return {m.parameters}; }

RigidTendonState rigidTendonState(const MillardCurves& c, const RigidTendonMuscle& m, double lmt, double vmt) {
  RigidTendonState s;
  const double lopt = m.optimalFibreLength;
  const double h = lopt * std::sin(m.pennationAngleAtOptimal);
  const double minLength = std::max(0.01 * lopt, h / std::sin(m.maximumPennationAngle));
  const double along = lmt - m.tendonSlackLength;
  double lm = std::sqrt(h * h + along * along);
  double cosA, vm;
  if (along <= 0 || lm < minLength) {
    // Fibre at its minimum length, at the maximum pennation angle; it does not move.
    lm = minLength;
    cosA = std::sqrt(std::max(0.0, 1 - (h / lm) * (h / lm)));
    vm = 0;
  } else {
    cosA = along / lm;
    vm = vmt * cosA;
  }
  s.fibreLength = lm;
  s.normFibreLength = lm / lopt;
  s.cosPennation = cosA;
  s.pennationAngle = std::acos(std::clamp(cosA, -1.0, 1.0));
  s.fibreVelocity = vm;
  s.normFibreVelocity = vm / (lopt * m.maxContractionVelocity);
  s.activeForceLength = c.activeForceLength.value(s.normFibreLength);
  s.forceVelocity = c.forceVelocity.value(s.normFibreVelocity);
  s.passiveForceLength = c.fibreForceLength.value(s.normFibreLength);
  s.activeForcePerActivation = m.maxIsometricForce * s.activeForceLength * s.forceVelocity * cosA;
  s.passiveForce = m.maxIsometricForce * s.passiveForceLength * cosA;
  return s;
}

}  // namespace myoknee::muscle
