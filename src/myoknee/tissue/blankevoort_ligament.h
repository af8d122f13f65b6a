// Blankevoort & Huiskes (1991) ligament bundle, with OpenSim JAM's Blankevoort1991Ligament
// conventions (../shared/specs/comak-jam.md §4). Pure functions of a few numbers.
#pragma once

#include "myoknee/model/tissue_parameters.h"

namespace myoknee::tissue {

using model::BlankevoortParameters;

struct LigamentForce {
  double spring = 0, damping = 0, total = 0;  ///< N, tension positive
  double strain = 0, strainRate = 0;
};

/// Strain ε = l/l0 − 1, ε̇ = l̇/l0.
///  spring  F_s = 0 (ε ≤ 0); k ε²/(2 ε_t) (0 < ε < ε_t); k (ε − ε_t/2) (ε ≥ ε_t) — C¹ at ε_t;
///  damping F_d = c ε̇ · s(ε/0.01) when ε > 0 and ε̇ > 0, else 0, with the quintic smooth step
///          s(x) = x³(10 − 15x + 6x²) on [0, 1] (0 below, 1 above);
///  total   F = max(0, F_s + F_d).
LigamentForce calcBlankevoortForce(const BlankevoortParameters& p, double length, double lengtheningSpeed);

/// Elastic energy (J) stored at `length`: ∫ F_s dl =
///  k l0 ε³/(6 ε_t) in the toe region, k l0 ε_t²/6 + ½ k l0 ε(ε − ε_t) in the linear region.
double calcBlankevoortEnergy(const BlankevoortParameters& p, double length);

/// The slack length that gives strain `referenceStrain` (> −1) at `referenceLength`: l/(1 + ε)
/// (OpenSim JAM's setSlackLengthFromReferenceStrain, with the reference pose's path length).
double slackLengthFromReferenceStrain(double referenceLength, double referenceStrain);

/// The slack length at which the spring force at `referenceLength` is `referenceForce` (N, ≥ 0):
/// the strain from inverting F_s (√(2 ε_t F/k) in the toe region, F/k + ε_t/2 above k ε_t/2), then
/// l/(1 + ε) (setSlackLengthFromReferenceForce). A zero force gives the reference length itself.
double slackLengthFromReferenceForce(const BlankevoortParameters& p, double referenceLength, double referenceForce);

}  // namespace myoknee::tissue
