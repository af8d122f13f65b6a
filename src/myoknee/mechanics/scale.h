// Model scaling as OpenSim's ScaleTool does it (ModelScaler, Model::scale, MarkerPlacer):
//  1. scale factors per body: measurements (mean over marker pairs of the experimental distance,
//     averaged over the frames of the time range, divided by the model's distance in the default
//     pose) and manual scales, in the setup's scaling_order, later steps replacing earlier ones;
//  2. the scaled spec: every location on a body multiplied by its body's factors (centres of
//     mass, joint and offset frames, markers, path points, wrap objects), CustomJoint translation
//     functions wrapped in a MultiplierFunction by the parent body's factor along their axis, the
//     inertia scaled (s² for equal factors, OpenSim's cylinder rule otherwise), masses either
//     scaled by s_x s_y s_z or, with preserve_mass_distribution, all multiplied by
//     subject mass / model mass; muscle optimal fibre and tendon slack lengths (and ligament slack
//     lengths) multiplied by the path length after / before scaling, both in the default pose
//     (OpenSim's Muscle::postScale);
//  3. marker placement: IK of the static pose (the marker frames of the time range averaged into
//     one), then every non-fixed model marker moved to its experimental position; markers the
//     marker file does not have are removed (OpenSim's deleteUnusedMarkers).
#pragma once

#include "myoknee/io/scale_settings.h"
#include "myoknee/marker_table.h"
#include "myoknee/mechanics/inverse_kinematics.h"
#include "myoknee/model/spec.h"

#include <optional>
#include <string>
#include <vector>

namespace myoknee::mechanics {

/// One measurement's result: its factor and the pairs' mean distances (m).
struct MeasurementResult {
  std::string name;
  double factor = 1.0;
  std::vector<double> experimentalDistance, modelDistance;  ///< per marker pair
};

/// The scale factors of every body of the spec (spec.bodies order).
struct BodyScales {
  std::vector<model::Vec3> factors;
  std::vector<MeasurementResult> measurements;  ///< the applied measurements, in setup order
};

/// Marker positions of every model marker (model order) at the default pose, in ground.
std::vector<SimTK::Vec3> calcDefaultMarkerPositions(const model::Model& model);

/// Scale factors from the settings. `markers` (the ModelScaler's marker file) is needed when the
/// scaling order has measurements. Throws InputError (naming the setup element) for a body or
/// marker that the model or the marker file does not have, a pair with no frame where both
/// markers are present, or a zero model distance.
BodyScales calcBodyScales(const model::Model& model, const io::ScaleSettings& settings, const MarkerTable* markers);

/// The spec scaled by `scales` (steps 2 of the header, without the muscle lengths, which need
/// compiled models: see scaleMuscleLengths). `subjectMass` ≤ 0 leaves the masses as the
/// geometric scaling makes them. Throws InputError for what is not supported: MovingPathPoints,
/// wrap objects and contact meshes on bodies scaled unequally along their axes.
model::ModelSpec scaleModelSpec(const model::ModelSpec& spec, const BodyScales& scales, bool preserveMassDistribution,
                                double subjectMass);

/// Multiplies each muscle's optimal fibre and tendon slack length, and each ligament's slack
/// length, of `scaledSpec` by L_scaled / L_generic, the path lengths of the two compiled models in
/// their default pose (the models must have the same muscles and ligaments, in order).
void scaleMuscleLengths(const model::Model& generic, const model::Model& scaled, model::ModelSpec& scaledSpec);

/// One frame of `markers` averaged over the frames closest to [start, end] (a marker's mean over
/// the frames where it is present; NaN when it never is), as OpenSim's MarkerData::averageFrames.
/// With `maxMovement` > 0 (m), a marker whose positions over those frames span a box with a longer
/// diagonal is an InputError naming it and the file (OpenSim's max_marker_movement).
MarkerTable averageMarkerFrames(const MarkerTable& markers, double start, double end, double maxMovement = -1);

/// The static pose and the placed markers.
struct MarkerPlacement {
  Eigen::VectorXd q;                    ///< the static pose, model coordinate order, SI
  FrameStatus status;
  MarkerErrors errors;                  ///< at the static pose, over the tracked markers
  std::vector<std::string> moved;       ///< markers moved to their experimental position
  std::vector<std::string> removed;     ///< model markers the marker file does not have
};

/// Marker placement on the compiled scaled model: solves the IK of `staticPose` (one frame) with
/// `tasks`, then writes the placed marker locations into `scaledSpec.markers` (in each marker's
/// own frame) and removes the markers the frame does not have.
MarkerPlacement placeMarkers(const model::Model& scaled, const MarkerTable& staticPose, const IKTaskSet& tasks,
                             model::ModelSpec& scaledSpec);

/// The placement step alone, at the given pose `q` (model coordinate order, SI): writes the placed
/// locations into `scaledSpec.markers`, removes the markers `staticPose` does not have, and fills
/// `moved` and `removed` of `out`.
void placeMarkersAtPose(const model::Model& scaled, const MarkerTable& staticPose, const Eigen::VectorXd& q,
                        model::ModelSpec& scaledSpec, MarkerPlacement& out);

/// The whole ScaleTool run.
struct ScaleResult {
  BodyScales scales;
  model::ModelSpec scaled;            ///< scaled (and, when placed, with the placed markers)
  std::optional<MarkerPlacement> placement;
  double genericMass = 0, scaledMass = 0;  ///< sums of body masses, kg
};

/// ScaleTool: scale factors, the scaled spec with its muscle lengths, then (when the MarkerPlacer
/// applies) marker placement on the static pose, the frames of `placerMarkers` averaged over the
/// MarkerPlacer's time range. `scalerMarkers` is needed for measurements, `placerMarkers` for placement.
ScaleResult runScaleTool(const model::ModelSpec& generic, const io::ScaleSettings& settings, const MarkerTable* scalerMarkers,
                         const MarkerTable* placerMarkers);

}  // namespace myoknee::mechanics
