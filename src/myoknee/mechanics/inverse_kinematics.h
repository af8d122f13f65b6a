// Inverse kinematics as OpenSim's InverseKinematicsTool poses it: per frame, the coordinates q
// that minimise
//     Σ_markers w_i |x_i(q) − m_i|²  +  Σ_coordinate tasks w_j (q_j − q_j*)²
// over the markers observed in that frame (NaN samples are skipped). Locked (and prescribed)
// coordinates stay at their default value, coupler-dependent coordinates follow their
// independent coordinate, clamped coordinates stay in their range. Solved by a projected
// Levenberg–Marquardt iteration on the analytic marker Jacobian, warm-started from the
// previous frame.
#pragma once

#include "myoknee/ik_tasks.h"
#include "myoknee/marker_table.h"
#include "myoknee/model/data.h"
#include "myoknee/table.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::mechanics {

using model::Data;
using model::Model;

/// A marker to track: model marker, its column in the MarkerTable, its weight.
struct IKMarkerTarget {
  model::MarkerId marker;
  int column = -1;
  double weight = 1.0;
};

/// A coordinate task: q_j held near `value` (SI) or, when `column` ≥ 0, near the column of the
/// coordinate table (SI after conversion) interpolated linearly at the frame's time.
struct IKCoordinateTarget {
  model::CoordinateId coordinate;
  double weight = 1.0;
  double value = 0.0;
  int column = -1;
};

/// The compiled IK problem for one model and one marker table: ids and columns resolved once.
struct IKProblem {
  std::vector<IKMarkerTarget> markers;          ///< markers with weight > 0 (tracked)
  std::vector<IKMarkerTarget> reportedMarkers;  ///< markers in the error report (tracked, as OpenSim reports them)
  std::vector<IKCoordinateTarget> coordinates;
  Table coordinateReference;  ///< coordinates for from_file tasks, SI (empty when none)
  double tolerance = 1e-10;       ///< convergence: largest step component (rad or m) and relative cost change
  int maxIterations = 200;
};

/// Builds the problem. With `tasks`, markers with an applied IKMarkerTask that are both in the
/// model and in the table are tracked with the task weight (OpenSim's rule: markers without a
/// task are not used); without `tasks`, every model marker found in the table is tracked with
/// weight 1. Coordinate tasks: default_value uses the model's default, manual_value the value
/// given (degrees for rotational coordinates), from_file a column of `coordinateFile` (an
/// OpenSim .mot; required then). Throws InputError when no marker is shared by the model and
/// the table, a task names a coordinate that does not exist, or a from_file column is missing.
IKProblem makeIKProblem(const Model& model, const MarkerTable& markers, const IKTaskSet* tasks,
                        const Table* coordinateFile = nullptr);

/// How one frame's solve ended (DESIGN habit 7: never hidden).
struct FrameStatus {
  bool converged = false;
  int iterations = 0;
  double cost = 0.0;  ///< weighted cost at the solution, m² (+ coordinate task terms)
  bool noMarkers = false;  ///< no tracked marker present: the previous frame's coordinates held, marker errors NaN, not converged
};

/// Marker errors of one frame as OpenSim reports them in <name>_ik_marker_errors.sto.
struct MarkerErrors {
  double totalSquared = 0.0;  ///< Σ |x_i − m_i|², unweighted, over the reported markers present, m²
  double rms = 0.0;           ///< sqrt(totalSquared / count), m
  double max = 0.0;           ///< largest |x_i − m_i|, m
  int count = 0;              ///< markers present in the frame
};

/// Preallocated buffers of the per-frame solve (no allocation inside solveIKFrame).
struct IKWorkspace {
  IKWorkspace(const Model& model, const IKProblem& problem);
  std::vector<int> free;        ///< coordinates solved for (not locked, dependent or prescribed)
  Eigen::MatrixXd dq_dz;        ///< ∂q/∂z: coordinates × free (couplers included)
  Eigen::VectorXd z, zTrial, zLower, zUpper, step, gradient, residual, residualTrial, coordinateGoal;
  Eigen::MatrixXd jacobian;     ///< residual rows × free
  Eigen::MatrixXd hessian, system;
  Eigen::MatrixXd secondOrder, jacobianPrev;  ///< secant estimate of Σ r ∇²r; previous Jacobian
  Eigen::VectorXd secantS, secantY, secantSS;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
  Eigen::VectorXd qTrial;
  std::vector<char> present, atBound;
};

/// Solves one frame of `markers` (row `frame`). Starts from data.q (warm start); locked
/// coordinates are set to their default first. On return data.q holds the solution and the
/// state is realized at it. Writes data.q, data.state, data.markers_G, data.markerJacobian.
FrameStatus solveIKFrame(const Model& model, Data& data, const IKProblem& problem, IKWorkspace& ws,
                         const MarkerTable& markers, Eigen::Index frame);

/// Marker errors at the realized state (data.markers_G must be current) for row `frame`.
MarkerErrors calcMarkerErrors(const Model& model, const Data& data, const IKProblem& problem,
                              const MarkerTable& markers, Eigen::Index frame);

/// The weighted IK cost Σ w_i |x_i − m_i|² + Σ w_j (q_j − q_j*)² at data.q as given (couplers
/// are not applied: this scores given coordinates). Realizes the state. Writes data.state,
/// data.markers_G.
double calcIKCost(const Model& model, Data& data, const IKProblem& problem, const MarkerTable& markers, Eigen::Index frame);

/// True when marker `column` of `frame` has finite x, y, z (OpenSim writes a missing marker as NaN).
bool markerPresent(const MarkerTable& markers, Eigen::Index frame, int column);

/// Frames [first, last] of `markers` whose times are closest to start and end (OpenSim's rule).
/// Throws InputError when the range lies outside the data.
std::pair<Eigen::Index, Eigen::Index> frameRange(const MarkerTable& markers, double start, double end);

/// The marker error table's header line on frames without markers.
inline constexpr const char* kNoMarkersNote =
    "markers_present: the tracked markers of the frame; where it is 0 the errors are undefined and written 0 (no NaN is written)";

/// The mean marker RMS error [m] over the rows of `errors` (a markerErrors table) that hold a
/// tracked marker; 0 when none does.
double meanMarkerRms(const Table& errors);

/// The result of a trial.
struct IKResult {
  Table coordinates;   ///< OpenSim .mot: labels = coordinate names in model order, rotational in degrees, inDegrees=yes
  /// total_squared_error, marker_error_RMS, marker_error_max (m², m, m), markers_present (the
  /// tracked markers the frame holds; 0: the errors are undefined and written 0, kNoMarkersNote).
  Table markerErrors;
  std::vector<FrameStatus> status;
};

/// Runs IK over the frames of `markers` closest to [start, end].
IKResult runInverseKinematics(const Model& model, const MarkerTable& markers, const IKProblem& problem,
                              double start, double end);

/// The marker error table at GIVEN coordinates (an OpenSim .mot), at the marker frames closest
/// to the table's times. Throws InputError when a time has no marker frame within half a sample.
Table calcMarkerErrorTable(const Model& model, const MarkerTable& markers, const IKProblem& problem,
                           const Table& coordinates);

}  // namespace myoknee::mechanics
