// The .osim edit of `myoknee couple-knee`: a 12-DoF knee made 1-DoF in the model's own XML
// (io/osim_write.cpp), and a reserve ForceSet without the actuators of the removed coordinates.
#pragma once

#include "myoknee/model/spec.h"

#include <optional>
#include <string>
#include <vector>

namespace myoknee::io {

/// A knee whose secondary coordinates become functions of its flexion (`myoknee couple-knee`):
/// what changes in the model, by the model's own names. mechanics::planKneeCoupling fills it;
/// writeCoupledKneeOsim writes it over the .osim's XML and mechanics::applyKneeCoupling over a
/// spec read from it (the two must agree: tests/test_mechanics_knee_coupling.cpp).
struct OsimKneeCoupling {
  std::string flexion;       ///< the knee's independent coordinate (a coordinate of kneeJoint)
  std::string kneeJoint;     ///< keeps only `flexion`
  std::string patellaJoint;  ///< empty: the model has no patellofemoral joint
  /// The secondary coordinates, removed from their joints (kneeJoint's others, patellaJoint's all).
  std::vector<std::string> removedCoordinates;
  /// The patella joint's one coordinate (set with a patella joint), equal to `flexion` through
  /// `coupler` (dependent = 1 · flexion + 0): an OpenSim joint's axes may use only its own coordinates.
  std::optional<model::CoordinateSpec> patellaCoordinate;
  std::optional<model::CouplerConstraintSpec> coupler;
  /// A TransformAxis (index 0..5: rotation1..3, translation1..3) of kneeJoint or patellaJoint with
  /// its new coordinate (flexion or the patella coordinate) and its function of it.
  struct Axis {
    std::string joint;
    int index = 0;
    std::string coordinate;
    model::FunctionSpec function;
  };
  std::vector<Axis> axes;
  /// Other coordinates locked at their default value (`couple-knee --lock`; e.g. DM's left patella).
  std::vector<std::string> lockedCoordinates;
  std::vector<std::string> removedForces;         ///< ForceSet elements, by name
  std::vector<std::string> removedContactMeshes;  ///< Smith2018ContactMesh components, by name
  /// A muscle path that ended on the patella, continued to the tibia along the patellar tendon.
  struct PathExtension {
    std::string muscle;
    int originalPoints = 0;                   ///< points before the extension
    std::vector<model::PathPointSpec> points;  ///< appended (fixed points)
    std::vector<model::PathWrapSpec> wraps;    ///< appended, with ranges over the new points
    double tendonSlackLength = 0;              ///< replaces the muscle's [m]
  };
  std::vector<PathExtension> extensions;
};

/// Writes `inputOsim` (an OpenSim 4 document, Version >= 40000) with `coupling` applied to its own
/// XML: the removed coordinates' <Coordinate> elements deleted from their joints, the locked ones
/// given <locked>true</locked>, the patella
/// coordinate added to the patella joint, each listed TransformAxis given its coordinate and
/// function (SimmSpline, PiecewiseLinearFunction, LinearFunction, Constant, PolynomialFunction or
/// MultiplierFunction, as OpenSim 4 names them inside a TransformAxis: `<SimmSpline name="function">`),
/// the coupler appended to the ConstraintSet (`isEnforced`, `coupled_coordinates_function`,
/// `independent_coordinate_names`, `dependent_coordinate_name`, `scale_factor`, as OpenSim 4.5 writes
/// them), the removed forces and contact meshes deleted, the extended paths' points and wraps
/// appended (the earlier wraps that spanned the whole path kept on their original points, `range`),
/// their tendon slack lengths set; every other element as it was, `note` as a comment at the top.
/// Written atomically. Throws InputError naming the file and element when the document is not
/// OpenSim 4 or an element of `coupling` is not in it.
void writeCoupledKneeOsim(const std::string& inputOsim, const OsimKneeCoupling& coupling, const std::string& note,
                          const std::string& outputPath);

/// Writes the ForceSet document `inputXml` (reserve actuators, as readActuatorForceSet reads) without
/// the CoordinateActuators on any of `coordinates`, atomically, and returns the names removed.
/// Throws InputError for a file without a ForceSet.
std::vector<std::string> writeForceSetWithoutCoordinates(const std::string& inputXml, const std::vector<std::string>& coordinates,
                                                         const std::string& note, const std::string& outputPath);


}  // namespace myoknee::io
