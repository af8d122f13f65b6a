#include "myoknee/model/custom_joint_mobilizer.h"

namespace myoknee::model {
namespace {

using SimTK::Real;
using SimTK::SpatialVec;
using SimTK::State;
using SimTK::Vec3;

/// θ_i and its first two derivatives with respect to its coordinate, for the six axes.
struct AxisValues {
  std::array<Real, 6> value{}, d1{}, d2{};
};

class CustomJointImpl final : public SimTK::MobilizedBody::Custom::Implementation {
 public:
  CustomJointImpl(SimTK::SimbodyMatterSubsystem& matter, int nq, const CustomJointAxes& axes, CustomJointBias bias)
      : Implementation(matter, nq, nq, 0), matter_(&matter), nq_(nq), axes_(axes), bias_(bias) {}

  Implementation* clone() const override { return new CustomJointImpl(*this); }
  void setIndex(SimTK::MobilizedBodyIndex mbx) { mbx_ = mbx; }

  SimTK::Transform calcMobilizerTransformFromQ(const State&, int, const Real* q) const override {
    AxisValues v;
    evaluate(q, false, v);
    SimTK::Rotation R = rotationAbout(0, v.value[0]) * rotationAbout(1, v.value[1]) * rotationAbout(2, v.value[2]);
    Vec3 p(0);
    for (int j = 3; j < 6; ++j) p += v.value[j] * Vec3(axes_.axis[j]);
    return SimTK::Transform(R, p);
  }

  SpatialVec multiplyByHMatrix(const State& s, int, const Real* u) const override {
    AxisValues v;
    std::array<Vec3, 3> w;
    prepare(s, false, v, w);
    SpatialVec V(Vec3(0), Vec3(0));
    for (int i = 0; i < 3; ++i)
      if (axes_.coordinate[i] >= 0) V[0] += w[i] * (v.d1[i] * u[axes_.coordinate[i]]);
    for (int j = 3; j < 6; ++j)
      if (axes_.coordinate[j] >= 0) V[1] += Vec3(axes_.axis[j]) * (v.d1[j] * u[axes_.coordinate[j]]);
    return V;
  }

  void multiplyByHTranspose(const State& s, const SpatialVec& F, int, Real* f) const override {
    AxisValues v;
    std::array<Vec3, 3> w;
    prepare(s, false, v, w);
    for (int k = 0; k < nq_; ++k) f[k] = 0;
    for (int i = 0; i < 3; ++i)
      if (axes_.coordinate[i] >= 0) f[axes_.coordinate[i]] += v.d1[i] * SimTK::dot(w[i], F[0]);
    for (int j = 3; j < 6; ++j)
      if (axes_.coordinate[j] >= 0) f[axes_.coordinate[j]] += v.d1[j] * SimTK::dot(Vec3(axes_.axis[j]), F[1]);
  }

  SpatialVec multiplyByHDotMatrix(const State& s, int, const Real* u) const override {
    AxisValues v;
    std::array<Vec3, 3> w, wdot;
    const Real* qdot = prepareRates(s, v, w, wdot);
    SpatialVec A(Vec3(0), Vec3(0));
    for (int i = 0; i < 3; ++i) {
      const int c = axes_.coordinate[i];
      if (c >= 0) A[0] += (wdot[i] * v.d1[i] + w[i] * (v.d2[i] * qdot[c])) * u[c];
    }
    for (int j = 3; j < 6; ++j) {
      const int c = axes_.coordinate[j];
      if (c >= 0) A[1] += Vec3(axes_.axis[j]) * (v.d2[j] * qdot[c] * u[c]);
    }
    return A;
  }

  void multiplyByHDotTranspose(const State& s, const SpatialVec& F, int, Real* f) const override {
    AxisValues v;
    std::array<Vec3, 3> w, wdot;
    const Real* qdot = prepareRates(s, v, w, wdot);
    for (int k = 0; k < nq_; ++k) f[k] = 0;
    for (int i = 0; i < 3; ++i) {
      const int c = axes_.coordinate[i];
      if (c >= 0) f[c] += SimTK::dot(wdot[i] * v.d1[i] + w[i] * (v.d2[i] * qdot[c]), F[0]);
    }
    for (int j = 3; j < 6; ++j) {
      const int c = axes_.coordinate[j];
      if (c >= 0) f[c] += v.d2[j] * qdot[c] * SimTK::dot(Vec3(axes_.axis[j]), F[1]);
    }
  }

 private:
  SimTK::Rotation rotationAbout(int i, Real angle) const { return SimTK::Rotation(angle, axes_.axis[i]); }

  void evaluate(const Real* q, bool second, AxisValues& v) const {
    for (int i = 0; i < 6; ++i) {
      const int c = axes_.coordinate[i];
      const Real x = c >= 0 ? q[c] : 0.0;
      v.value[i] = axes_.function[i]->calc(x, 0);
      if (c >= 0) {
        v.d1[i] = axes_.function[i]->calc(x, 1);
        if (second) v.d2[i] = axes_.function[i]->calc(x, 2);
      }
    }
  }

  /// This mobilizer's q (and u) in the state, without copying.
  const Real* stateQ(const State& s) const { return &matter_->getQ(s)[matter_->getMobilizedBody(mbx_).getFirstQIndex(s)]; }
  const Real* stateU(const State& s) const { return &matter_->getU(s)[matter_->getMobilizedBody(mbx_).getFirstUIndex(s)]; }

  /// Axis values and the rotation axes in F: w₁ = a₁, w₂ = R₁ a₂, w₃ = R₁R₂ a₃.
  void prepare(const State& s, bool second, AxisValues& v, std::array<Vec3, 3>& w) const {
    evaluate(stateQ(s), second, v);
    const SimTK::Rotation R1 = rotationAbout(0, v.value[0]);
    const SimTK::Rotation R12 = R1 * rotationAbout(1, v.value[1]);
    w[0] = Vec3(axes_.axis[0]);
    w[1] = R1 * Vec3(axes_.axis[1]);
    w[2] = R12 * Vec3(axes_.axis[2]);
  }

  /// As prepare(), with second derivatives and the axis rates ẇ_i of the chosen bias; returns q̇ (= u).
  const Real* prepareRates(const State& s, AxisValues& v, std::array<Vec3, 3>& w, std::array<Vec3, 3>& wdot) const {
    prepare(s, true, v, w);
    const Real* qdot = stateU(s);
    if (bias_ == CustomJointBias::Exact) {
      // ẇ_i = (Σ_{l<i} w_l θ̇_l) × w_i.
      Vec3 omega(0);
      for (int i = 0; i < 3; ++i) {
        wdot[i] = omega % w[i];
        const int c = axes_.coordinate[i];
        if (c >= 0) omega += w[i] * (v.d1[i] * qdot[c]);
      }
      return qdot;
    }
    // FunctionBased: ω with only mobility 0 moving, and with every mobility but 2 (all when nq < 3).
    Vec3 omega0(0), omegaNot2(0);
    for (int i = 0; i < 3; ++i) {
      const int c = axes_.coordinate[i];
      if (c < 0) continue;
      const Vec3 wi = w[i] * (v.d1[i] * qdot[c]);
      if (c == 0) omega0 += wi;
      if (c != 2 || nq_ < 3) omegaNot2 += wi;
    }
    wdot[0] = Vec3(0);
    wdot[1] = omega0 % w[1];
    wdot[2] = omegaNot2 % w[2];
    return qdot;
  }

  const SimTK::SimbodyMatterSubsystem* matter_;
  SimTK::MobilizedBodyIndex mbx_;
  int nq_;
  CustomJointAxes axes_;
  CustomJointBias bias_;
};

}  // namespace

SimTK::MobilizedBody addCustomJointMobilizer(SimTK::SimbodyMatterSubsystem& matter, SimTK::MobilizedBody& parent,
                                             const SimTK::Transform& X_PF, const SimTK::Body& body,
                                             const SimTK::Transform& X_BM, int nq, const CustomJointAxes& axes,
                                             CustomJointBias bias) {
  auto* impl = new CustomJointImpl(matter, nq, axes, bias);
  SimTK::MobilizedBody::Custom mobod(parent, impl, X_PF, body, X_BM);
  // The implementation reads its q and u from the state, so it needs its own index; Simbody owns it.
  impl->setIndex(mobod.getMobilizedBodyIndex());
  return mobod;
}

}  // namespace myoknee::model
