#include "myoknee/muscle/ceinms_subject.h"

#include "myoknee/error.h"

namespace myoknee::muscle {

CeinmsCurves ceinmsSubjectCurves(const io::CeinmsSubject& subject) {
  CeinmsCurves c = CeinmsCurves::defaults();
  for (const auto& cs : subject.curves) {
    CeinmsCurve curve(cs.x, cs.y);
    if (cs.name == "activeForceLength") c.activeForceLength = curve;
    else if (cs.name == "passiveForceLength") c.passiveForceLength = curve;
    else if (cs.name == "forceVelocity") c.forceVelocity = curve;
    else if (cs.name == "tendonForceStrain") c.tendonForceStrain = curve;
    else throw InputError(inputMessage("subject", "curve " + cs.name, "unknown curve name"));
  }
  return c;
}

const io::CeinmsDofSpec& ceinmsSubjectDof(const io::CeinmsSubject& subject, const std::string& name) {
  for (const auto& d : subject.dofs)
    if (d.name == name) return d;
  throw InputError(inputMessage("subject", "<dofSet>", "no DoF named '" + name + "' (the calibration step names it)"));
}

OpenLoopMtuParameters ceinmsMtuParameters(const io::CeinmsSubject& subject, const io::CeinmsMtuSpec& m) {
  OpenLoopMtuParameters p;
  p.mtu.maxIsometricForce = m.maxIsometricForce;
  p.mtu.optimalFibreLength = m.optimalFibreLength;
  p.mtu.tendonSlackLength = m.tendonSlackLength;
  p.mtu.pennationAngleAtOptimal = m.pennationAngle;
  p.mtu.maxContractionVelocity = m.maxContractionVelocity;
  p.mtu.strengthCoefficient = m.strengthCoefficient;
  p.mtu.damping = m.damping >= 0 ? m.damping : subject.damping;
  p.mtu.percentageChange = subject.percentageChange;
  p.c1 = m.c1;
  p.c2 = m.c2;
  p.shapeFactor = m.shapeFactor;
  return p;
}

}  // namespace myoknee::muscle
