#include "myoknee/muscle/open_loop.h"

#include "myoknee/muscle/activation.h"
#include "myoknee/muscle/rigid_tendon.h"

#include <algorithm>
#include <cmath>

namespace myoknee::muscle {

void OpenLoopWorkspace::reserve(long frames) {
  const auto n = static_cast<std::size_t>(std::max(frames, 2L));
  if (b.size() < n) b.resize(n), c.resize(n), d.resize(n), fibreLength.resize(n), velocity.resize(n);
}

void ceinmsFibreVelocities(const double* t, const double* lm, long n, bool online, OpenLoopWorkspace& ws, double* v) {
  ws.reserve(n);
  if (n < 2) {
    if (n == 1) v[0] = 0;
    return;
  }
  if (!online) {
    // The spline through the whole trace; its derivative at knot k is b[k].
    fmmSpline(t, lm, static_cast<std::size_t>(n), ws.b.data(), ws.c.data(), ws.d.data());
    std::copy(ws.b.data(), ws.b.data() + n, v);
    return;
  }
  constexpr long window = 15;
  v[0] = 0;
  for (long k = 1; k < n; ++k) {
    const long first = std::max(0L, k - window + 1), m = k - first + 1;
    fmmSpline(t + first, lm + first, static_cast<std::size_t>(m), ws.b.data(), ws.c.data(), ws.d.data());
    v[k] = ws.b[static_cast<std::size_t>(m - 1)];  // the derivative at the newest knot
  }
}

double simulateOpenLoopMtu(const CeinmsCurves& curves, const OpenLoopMtuParameters& p, const OpenLoopTrial& trial,
                           long j, OpenLoopWorkspace& ws, const OpenLoopMtuOutput& out) {
  const long nf = trial.frames();
  ws.reserve(nf);
  const ActivationFilter filter = makeActivationFilter(p.c1, p.c2, "activation");
  NeuralState state;
  double* lm = ws.fibreLength.data();
  // Activation: the filter steps on every EMG sample up to the first frame's sample; after that on
  // every sample (framePacedActivation false) or once per frame on the frame's sample (true, as
  // CEINMS's offline/calibration path does). The shape is applied at the frames. a is kept in unitForce until the forces are computed.
  double* a = out.unitForce;
  long sample = 0;
  for (long k = 0; k < nf; ++k) {
    const long target = trial.frameSample[static_cast<std::size_t>(k)];
    double u = 0;
    if (k == 0 && trial.steadyStart) {
      const double e0 = std::clamp(trial.excitation(target, j), 0.0, 1.0);
      state = {e0, e0, e0, e0, 3};
      u = neuralActivation(filter, state, e0);
      pushNeural(state, u, e0);
      sample = target + 1;
    } else if (k > 0 && trial.framePacedActivation) {
      u = stepNeural(filter, state, trial.excitation(target, j));  // one step per frame (CEINMS offline)
      sample = target + 1;
    } else {
      for (; sample <= target; ++sample) u = stepNeural(filter, state, trial.excitation(sample, j));
    }
    a[k] = exponentialActivation(u, p.shapeFactor);
    if (out.activation) out.activation[k] = a[k];
    lm[k] = ceinmsStiffFibreLength(p.mtu, trial.lmt(k, j));
  }
  if (out.fibreLength) std::copy(lm, lm + nf, out.fibreLength);
  double* v = ws.velocity.data();
  ceinmsFibreVelocities(trial.frameTime.data(), lm, nf, trial.onlineVelocity, ws, v);
  if (out.fibreVelocity) std::copy(v, v + nf, out.fibreVelocity);
  double penalty = 0;
  if (!trial.seedCurves.empty()) {
    // The seed's rigid-tendon muscle at unit strength; v is reused for the MTU speed.
    const muscle::MillardCurves& curves = trial.seedCurves[static_cast<std::size_t>(j)];
    const muscle::RigidTendonMuscle m{static_cast<const model::MuscleParameters&>(p.mtu)};
    ceinmsFibreVelocities(trial.frameTime.data(), &trial.lmt(0, j), nf, trial.onlineVelocity, ws, v);
    for (long k = 0; k < nf; ++k) {
      const muscle::SeedMuscleForce f = muscle::seedMuscleForce(curves, m, a[k], trial.lmt(k, j), v[k]);
      out.unitForce[k] = f.force;
      penalty += fibreLengthPenalty(f.state.normFibreLength);
    }
    return penalty;
  }
  CeinmsMtuParameters unit = p.mtu;
  unit.strengthCoefficient = 1;
  for (long k = 0; k < nf; ++k) {
    const double vm = v[k];
    out.unitForce[k] = ceinmsFibreForce(curves, unit, a[k], lm[k], vm).force;
    penalty += fibreLengthPenalty(lm[k] / p.mtu.optimalFibreLength);
  }
  return penalty;
}

}  // namespace myoknee::muscle
