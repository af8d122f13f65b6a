// The medial and lateral compartments of a tibial insert's articular surface, from its geometry
// (issue 26 item 5): the faces on either side of the plane halfway between the two dwell points
// (the lowest points of the two dished condylar tracks), in the insert mesh's own frame. The
// tibiofemoral contact force is split by it (tissue/contact_compartments.h; the joint-mechanics
// contact table's medial and lateral columns), rather than by the sign of z of the mesh frame
// (JAM's regions 4 and 5), which is the insert's split only when that frame happens to be centred
// on it and aligned with the tibia.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace myoknee::model {

class Model;

enum InsertCompartment : std::uint8_t { kNoCompartment = 0, kMedialCompartment = 1, kLateralCompartment = 2 };

struct InsertCompartments {
  bool found = false;  ///< two dwell points on either side were found
  Eigen::Vector3d medialDwell = Eigen::Vector3d::Zero(), lateralDwell = Eigen::Vector3d::Zero();  ///< mesh frame
  Eigen::Vector3d planePoint = Eigen::Vector3d::Zero();   ///< midpoint of the dwells
  Eigen::Vector3d planeNormal = Eigen::Vector3d::Zero();  ///< unit, ⊥ up, towards the medial dwell
  std::vector<std::uint8_t> compartment;                  ///< per triangle (InsertCompartment)
};

/// Splits an insert's triangles (their centres, in the mesh frame) into two compartments.
/// `up` is the tibia's long axis (proximal) and `medial` the direction towards the knee's medial
/// side, both in the mesh frame (need not be unit or exactly orthogonal). The centres are first
/// halved at the middle of their medial extent; on each half the dwell point is the mean centre of
/// the triangles within `dwellBand` of that half's lowest point along `up`; the split plane passes
/// through the dwells' midpoint, normal to their separation with its `up` part removed; the halving
/// and the dwells are then redone once about that plane. Every triangle gets a compartment by the
/// side of the plane its centre is on (on the plane: medial). found = false (and every triangle
/// kNoCompartment) when a side has no triangle.
InsertCompartments splitInsertCompartments(const std::vector<Eigen::Vector3d>& centers, const Eigen::Vector3d& up,
                                           const Eigen::Vector3d& medial, double dwellBand = 2e-4);

/// The compartments of contact mesh `contactMesh` of a model (Model::contactMeshes() index) when
/// it sits on a tibia (a body named tibia…_r or tibia…_l): `up` is the mesh's area-weighted mean
/// normal (the insert's own axis, on the side of the tibia's y) and `medial` the body's −z on a
/// right tibia, +z on a left one (OpenSim's axes), in the mesh frame. found = false for any other
/// mesh.
InsertCompartments tibialInsertCompartments(const Model& model, int contactMesh);

}  // namespace myoknee::model
