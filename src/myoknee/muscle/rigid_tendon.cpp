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

SeedMuscleForce seedMuscleForce(const MillardCurves& c, const RigidTendonMuscle& m, double a, double lmt, double vmt) {
  SeedMuscleForce out;
  out.state = rigidTendonState(c, m, lmt, vmt);
  const RigidTendonState& s = out.state;
  out.perActivation = s.activeForcePerActivation;
  out.force = a * out.perActivation;
  const double along = lmt - m.tendonSlackLength;
  const double h = m.optimalFibreLength * std::sin(m.pennationAngleAtOptimal);
  const double minLength = std::max(0.01 * m.optimalFibreLength, h / std::sin(m.maximumPennationAngle));
  if (along <= 0 || std::sqrt(h * h + along * along) < minLength) return out;  // held at the minimum length: no motion
  const CurveValue fl = c.activeForceLength.evaluate(s.normFibreLength);
  const CurveValue fv = c.forceVelocity.evaluate(s.normFibreVelocity);
  const double cosA = s.cosPennation, sin2 = 1 - cosA * cosA, lm = s.fibreLength;
  const double vScale = m.optimalFibreLength * m.maxContractionVelocity;
  const double dCos = sin2 / lm;                     // ∂cos α/∂lMT
  const double dNormLength = cosA / m.optimalFibreLength;  // ∂l̃M/∂lMT
  const double dNormSpeed = vmt * dCos / vScale;     // ∂ṽM/∂lMT
  out.dForceDLength = a * m.maxIsometricForce *
                      (fl.derivative * dNormLength * fv.value * cosA + fl.value * fv.derivative * dNormSpeed * cosA +
                       fl.value * fv.value * dCos);
  out.dForceDSpeed = a * m.maxIsometricForce * fl.value * fv.derivative * cosA * cosA / vScale;
  return out;
}

}  // namespace myoknee::muscle
