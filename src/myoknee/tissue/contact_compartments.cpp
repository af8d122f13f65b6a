// Contact resultants per insert compartment (contact_compartments.h).
#include "myoknee/tissue/contact_compartments.h"

#include "myoknee/tissue/contact_accumulator.h"

namespace myoknee::tissue {

void calcCompartmentSummaries(const model::ContactMesh& casting, const model::InsertCompartments& compartments,
                              const model::ContactPairState& state, std::array<model::ContactSummary, 2>& out) {
  std::array<detail::Accumulator, 2> sums;
  if (compartments.found)
    for (int i = 0; i < casting.numTriangles(); ++i) {
      const double p = state.pressure[static_cast<size_t>(i)];
      if (!(p > 0)) continue;
      const double A = casting.areas[static_cast<size_t>(i)];
      const Eigen::Vector3d f = -p * A * casting.normals[static_cast<size_t>(i)];
      const int k = compartments.compartment[static_cast<size_t>(i)] == model::kMedialCompartment ? 0 : 1;
      sums[static_cast<size_t>(k)].add(casting.centers[static_cast<size_t>(i)], f, state.depth[static_cast<size_t>(i)], p, A,
                                       state.energy[static_cast<size_t>(i)]);
    }
  for (int k = 0; k < 2; ++k) sums[static_cast<size_t>(k)].finish(out[static_cast<size_t>(k)]);
}

}  // namespace myoknee::tissue
