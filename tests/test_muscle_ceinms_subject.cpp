// A CEINMS subject as the muscle level takes it (muscle/ceinms_subject.h): each MTU's own values,
// damping from mtuDefault where the MTU gives none, percentageChange always from mtuDefault (as
// CEINMS, ceinms.md §3, §8); the curves of mtuDefault over CEINMS's defaults; and, on CEINMS's own
// calibrated subject, every MTU mapped with mtuDefault's damping and percentageChange.
#include "myoknee/muscle/ceinms_subject.h"

#include "shared_data.h"

#include <gtest/gtest.h>

using namespace myoknee;

namespace {

io::CeinmsMtuSpec mtu(const std::string& name, double damping) {
  io::CeinmsMtuSpec m;
  m.name = name;
  m.c1 = -0.6;
  m.c2 = 0.2;
  m.shapeFactor = -1.8;
  m.optimalFibreLength = 0.11;
  m.pennationAngle = 0.15;
  m.tendonSlackLength = 0.31;
  m.maxIsometricForce = 900;
  m.strengthCoefficient = 1.4;
  m.maxContractionVelocity = 7;
  m.damping = damping;
  return m;
}

}  // namespace

TEST(CeinmsSubject, MtuValuesAndMtuDefaultsForWhatTheMtuDoesNotGive) {
  io::CeinmsSubject s;
  s.damping = 0.05;
  s.percentageChange = 0.2;
  s.mtus = {mtu("own_damping", 0.3), mtu("default_damping", -1)};
  const muscle::OpenLoopMtuParameters own = muscle::ceinmsMtuParameters(s, s.mtus[0]);
  const muscle::OpenLoopMtuParameters dflt = muscle::ceinmsMtuParameters(s, s.mtus[1]);
  for (const auto* p : {&own, &dflt}) {
    EXPECT_EQ(p->mtu.maxIsometricForce, 900);
    EXPECT_EQ(p->mtu.optimalFibreLength, 0.11);
    EXPECT_EQ(p->mtu.tendonSlackLength, 0.31);
    EXPECT_EQ(p->mtu.pennationAngleAtOptimal, 0.15);
    EXPECT_EQ(p->mtu.maxContractionVelocity, 7);
    EXPECT_EQ(p->mtu.strengthCoefficient, 1.4);
    EXPECT_EQ(p->mtu.percentageChange, 0.2);  // global, mtuDefault's
    EXPECT_EQ(p->c1, -0.6);
    EXPECT_EQ(p->c2, 0.2);
    EXPECT_EQ(p->shapeFactor, -1.8);
  }
  EXPECT_EQ(own.mtu.damping, 0.3);
  EXPECT_EQ(dflt.mtu.damping, 0.05);
}

TEST(CeinmsSubject, CurvesOverTheDefaultsAndUnknownNamesAreErrors) {
  io::CeinmsSubject s;
  s.curves.push_back({"tendonForceStrain", {0, 0.05, 0.1}, {0, 1, 2}});
  const muscle::CeinmsCurves c = muscle::ceinmsSubjectCurves(s);
  const muscle::CeinmsCurves d = muscle::CeinmsCurves::defaults();
  EXPECT_EQ(c.tendonForceStrain.x(), (std::vector<double>{0, 0.05, 0.1}));
  EXPECT_EQ(c.activeForceLength.x(), d.activeForceLength.x());
  EXPECT_EQ(c.activeForceLength.y(), d.activeForceLength.y());
  EXPECT_EQ(c.forceVelocity.y(), d.forceVelocity.y());
  s.curves.push_back({"stiffness", {0, 1}, {0, 1}});
  test::expectInputError([&] { muscle::ceinmsSubjectCurves(s); }, {"subject", "curve stiffness", "unknown curve name"});
  s.dofs.push_back({"knee", {"a", "b"}});
  EXPECT_EQ(muscle::ceinmsSubjectDof(s, "knee").mtuNames.size(), 2u);
  test::expectInputError([&] { muscle::ceinmsSubjectDof(s, "hip"); }, {"subject", "<dofSet>", "no DoF named 'hip'"});
}

// CEINMS's own calibrated subject gives damping and percentageChange in mtuDefault only.
TEST(CeinmsSubject, CeinmsCalibratedSubjectTakesMtuDefaultsDampingAndPercentageChange) {
  MYOKNEE_REQUIRE_DATA("ceinms/reference-calibration/calibratedSubject.xml");
  const io::CeinmsSubject s = io::readCeinmsSubject(test::dataPath("ceinms/reference-calibration/calibratedSubject.xml"));
  ASSERT_FALSE(s.mtus.empty());
  for (const auto& m : s.mtus) {
    EXPECT_LT(m.damping, 0) << m.name;  // none of its own
    const muscle::OpenLoopMtuParameters p = muscle::ceinmsMtuParameters(s, m);
    EXPECT_EQ(p.mtu.damping, s.damping) << m.name;
    EXPECT_EQ(p.mtu.percentageChange, s.percentageChange) << m.name;
    EXPECT_EQ(p.mtu.maxIsometricForce, m.maxIsometricForce) << m.name;
    EXPECT_EQ(p.mtu.strengthCoefficient, m.strengthCoefficient) << m.name;
  }
  EXPECT_EQ(s.damping, 0.1);
  EXPECT_EQ(s.percentageChange, 0.15);
}
