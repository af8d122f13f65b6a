// The parameters of the knee's tissue elements as the Model holds them (plain numbers, SI units);
// the kernels that use them live in tissue/ (blankevoort_ligament.h, elastic_foundation.h,
// articular_contact.h), which re-export these names.
#pragma once

#include <string>

namespace myoknee::model {

/// Blankevoort1991Ligament: k linear stiffness in N per unit strain; l0 slack length (m);
/// transition strain ε_t; damping c in N·s per unit strain.
struct BlankevoortParameters {
  double linearStiffness = 1.0;
  double slackLength = 1.0;
  double transitionStrain = 0.06;
  double dampingCoefficient = 0.003;
};

/// The elastic-foundation law of a contact pair (elastic_foundation_formulation).
enum class FoundationLaw { Linear, Nonlinear };

/// Smith2018ArticularContactForce: the properties of the force element (not of the meshes).
struct ContactPairParameters {
  std::string name;
  FoundationLaw law = FoundationLaw::Linear;
  bool lumped = true;            ///< use_lumped_contact_model
  double minProximity = 0;       ///< [m]; rays hitting at d < min count as no hit
  double maxProximity = 0.01;    ///< [m]; rays hitting at d > max count as no hit
};

}  // namespace myoknee::model
