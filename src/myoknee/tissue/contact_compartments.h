// The tibiofemoral contact force split by the insert's own compartments (issue 26 item 5;
// model/insert_compartments.h), from the per-triangle pressures a contact evaluation left.
#pragma once

#include "myoknee/model/contact_state.h"
#include "myoknee/model/insert_compartments.h"

#include <array>

namespace myoknee::tissue {

/// The resultants of the casting mesh's triangles in each compartment ([0] medial, [1] lateral),
/// summed as ContactPairState::regional is (force −p·A·n at each triangle centre, moment about the
/// mesh origin, centres of pressure and proximity, area, pressure and proximity statistics,
/// energy; in the casting mesh frame), from the depths, pressures and energies of the last
/// calcArticularContact in `state`. Both zero (centres NaN) when `compartments` was not found.
/// Allocates nothing.
void calcCompartmentSummaries(const model::ContactMesh& casting, const model::InsertCompartments& compartments,
                              const model::ContactPairState& state, std::array<model::ContactSummary, 2>& out);

}  // namespace myoknee::tissue
