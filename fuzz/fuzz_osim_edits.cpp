// Fuzz target: the writers that read an .osim (or ForceSet) document and write it edited
// (io/osim_write.cpp): writeForceSetWithoutCoordinates, writeOsimMarkerSet,
// writeOsimWithMuscleValues, writeCoupledKneeOsim with a fixed coupling of a lenhart2015-style
// 12-DoF knee (knee_r, pf_r), and writeScaledOsim with the spec readOsim reads from the same
// bytes. The same bytes to each; each must answer bad bytes with InputError (nothing written).
#include "fuzz_input.h"
#include "myoknee/io/osim.h"
#include "myoknee/io/osim_knee_coupling.h"

namespace {

myoknee::io::OsimKneeCoupling lenhartCoupling() {
  using myoknee::model::FunctionSpec;
  myoknee::io::OsimKneeCoupling k;
  k.flexion = "knee_flex_r";
  k.kneeJoint = "knee_r";
  k.patellaJoint = "pf_r";
  k.removedCoordinates = {"knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r",
                          "pf_flex_r",  "pf_rot_r",   "pf_tilt_r", "pf_tx_r",   "pf_ty_r", "pf_tz_r"};
  myoknee::model::CoordinateSpec pc;
  pc.name = "pf_flex_r";
  pc.joint = "pf_r";
  k.patellaCoordinate = pc;
  myoknee::model::CouplerConstraintSpec c;
  c.name = "pf_flex_r_coupler";
  c.dependentCoordinate = "pf_flex_r";
  c.independentCoordinates = {"knee_flex_r"};
  c.function = FunctionSpec::linear(1, 0);
  k.coupler = c;
  FunctionSpec spline;
  spline.kind = FunctionSpec::Kind::SimmSpline;
  spline.x = {0, 0.5, 1, 1.5};
  spline.y = {0, 0.01, 0.03, 0.02};
  k.axes = {{"knee_r", 1, "knee_flex_r", spline}, {"knee_r", 3, "knee_flex_r", FunctionSpec::constant(0.001)},
            {"pf_r", 0, "pf_flex_r", FunctionSpec::linear(0.7, 0)}};
  return k;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const myoknee::io::OsimKneeCoupling coupling = lenhartCoupling();
  return myoknee::fuzz::fuzzFile(data, size, "input.osim", [](const std::string& path) {
    using namespace myoknee;
    const std::string out = (fuzz::scratchDir() / "output.xml").string();
    const auto attempt = [&](auto edit) {
      try {
        edit();
      } catch (const InputError&) {
      }
    };
    attempt([&] { (void)io::writeForceSetWithoutCoordinates(path, {"knee_add_r", "pf_flex_r"}, "fuzz", out); });
    attempt([&] { io::writeOsimMarkerSet(path, out); });
    attempt([&] { io::writeOsimWithMuscleValues(path, {{"vasmed_r", 3000, 0.09, 0.12}}, "fuzz", out); });
    attempt([&] { io::writeCoupledKneeOsim(path, coupling, "fuzz", out); });
    attempt([&] { io::writeScaledOsim(path, io::readOsim(path), "fuzz", out); });
  });
}
