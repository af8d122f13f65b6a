// Plain description of a musculoskeletal model, filled by the readers (io::readOsim) and
// validated and turned into a Model by compile(). No behaviour lives here: only data, in SI
// units (m, kg, s, rad), with OpenSim's names kept so that outputs use the user's vocabulary.
#pragma once

#include "myoknee/model/muscle_parameters.h"
#include "myoknee/model/triangle_mesh.h"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace myoknee::model {

using Vec3 = Eigen::Vector3d;

/// A scalar function of one variable as OpenSim defines them (Constant, LinearFunction,
/// SimmSpline, PiecewiseLinearFunction, PolynomialFunction, GCVSpline, MultiplierFunction).
/// Evaluated by calcFunction() in model/function.h.
struct FunctionSpec {
  enum class Kind { Constant, Linear, SimmSpline, PiecewiseLinear, Polynomial, GCVSpline, Multiplier };
  Kind kind = Kind::Constant;
  double value = 0.0;                 ///< Constant: the value
  std::vector<double> coefficients;   ///< Linear: {slope, intercept}; Polynomial: highest power first (OpenSim order); GCVSpline: fitted B-spline coefficients when the file has them
  std::vector<double> x, y;           ///< spline and piecewise-linear knots
  int degree = 5;                     ///< GCVSpline degree (1, 3, 5 or 7)
  double scale = 1.0;                 ///< Multiplier: scale applied to `inner`
  std::shared_ptr<const FunctionSpec> inner;  ///< Multiplier: the scaled function

  static FunctionSpec constant(double v) { FunctionSpec f; f.kind = Kind::Constant; f.value = v; return f; }
  static FunctionSpec linear(double slope, double intercept) {
    FunctionSpec f; f.kind = Kind::Linear; f.coefficients = {slope, intercept}; return f;
  }
};

/// Where a spec element came from in its file, for error messages ("file: element 'name'").
struct SourceRef {
  std::string file;
  std::string xmlPath;  ///< e.g. /OpenSimDocument/Model/JointSet/objects/CustomJoint[@name='knee_r']
};

/// A rigid body. Inertia is about the centre of mass, in the body frame (OpenSim's convention).
struct BodySpec {
  std::string name;
  double mass = 0.0;
  Vec3 massCenter = Vec3::Zero();
  /// Ixx Iyy Izz Ixy Ixz Iyz about the centre of mass, body frame.
  std::array<double, 6> inertia{0, 0, 0, 0, 0, 0};
  std::vector<std::string> meshFiles;  ///< display geometry (attached_geometry / DisplayGeometry)
  SourceRef source;
};

/// A frame fixed on a body (PhysicalOffsetFrame, or the implicit frames of OpenSim 3 joints).
/// `parent` is the name of another frame or body ("ground" for the ground frame).
struct FrameSpec {
  /// Unique name: the OpenSim component path of 4.x offset frames (e.g. /jointset/knee_r/femur_r_offset,
  /// /bodyset/femur_r/femur_implant); for the implicit joint frames of 3.x models the path OpenSim 4
  /// would give them (/jointset/<joint>/<parent body>_offset and .../<child body>_offset).
  std::string name;
  std::string parent;   ///< parent frame or body name, resolved by compile
  Vec3 translation = Vec3::Zero();
  Vec3 orientation = Vec3::Zero();  ///< body-fixed x-y-z rotation sequence, rad
  std::vector<std::string> meshFiles;  ///< display geometry attached to the frame
};

/// One of the six axes of an OpenSim SpatialTransform.
struct TransformAxisSpec {
  std::vector<std::string> coordinates;  ///< independent coordinates (OpenSim allows 0 or 1 here)
  Vec3 axis = Vec3::UnitX();
  FunctionSpec function = FunctionSpec::constant(0.0);
};

enum class MotionType { Rotational, Translational, Coupled };

struct CoordinateSpec {
  std::string name;
  std::string joint;
  MotionType motionType = MotionType::Rotational;
  /// The type OpenSim 4 gives the coordinate, derived from its joint's axes; differs from
  /// motionType where a 3.x model declares a Coupled coordinate rotational (GC5's
  /// knee_angle_r_beta). Unset: motionType.
  std::optional<MotionType> opensim4MotionType;
  double defaultValue = 0.0;
  double defaultSpeed = 0.0;
  double rangeMin = -1e9, rangeMax = 1e9;
  bool clamped = false;
  bool locked = false;
  bool prescribed = false;
  std::optional<FunctionSpec> prescribedFunction;
};

enum class JointType { Custom, Weld, Pin };

/// A joint between a parent and a child frame. For CustomJoint, `axes` holds the six
/// TransformAxis entries, rotations first. `coordinates` lists the joint's coordinate names in
/// the order that the joint defines them (they are the joint's generalized coordinates).
struct JointSpec {
  std::string name;
  JointType type = JointType::Custom;
  std::string parentFrame;  ///< frame or body name
  std::string childFrame;   ///< frame or body name; its body is the joint's child body
  std::vector<std::string> coordinates;
  std::array<TransformAxisSpec, 6> axes;
  SourceRef source;
};

/// CoordinateCouplerConstraint: dependent = f(independent).
struct CouplerConstraintSpec {
  std::string name;
  std::vector<std::string> independentCoordinates;
  std::string dependentCoordinate;
  FunctionSpec function;
  double scaleFactor = 1.0;
  bool enabled = true;
};

struct MarkerSpec {
  std::string name;
  std::string frame;  ///< body or frame name
  Vec3 location = Vec3::Zero();
  bool fixed = false;
};

// ---- Force elements: parsed now, used by the muscle, tissue and solver stages. ----

/// A wrap object attached to a body (WrapEllipsoid, WrapCylinder, WrapSphere, WrapTorus).
struct WrapObjectSpec {
  enum class Kind { Ellipsoid, Cylinder, Sphere, Torus };
  Kind kind = Kind::Ellipsoid;
  std::string name;
  std::string frame;  ///< body or frame the object is fixed on
  Vec3 translation = Vec3::Zero();
  Vec3 xyzBodyRotation = Vec3::Zero();
  Vec3 dimensions = Vec3::Zero();  ///< ellipsoid radii
  double radius = 0.0;             ///< sphere/cylinder radius
  double length = 0.0;             ///< cylinder length
  double innerRadius = 0.0, outerRadius = 0.0;  ///< torus
  std::string quadrant = "all";
  bool active = true;
};

/// A path point: fixed, ConditionalPathPoint (active while `coordinate` is in range) or
/// MovingPathPoint (location components as functions of coordinates).
struct PathPointSpec {
  enum class Kind { Fixed, Conditional, Moving };
  Kind kind = Kind::Fixed;
  std::string name;
  std::string frame;
  Vec3 location = Vec3::Zero();
  std::string coordinate;          ///< Conditional
  double rangeMin = 0, rangeMax = 0;
  std::optional<FunctionSpec> xLocation, yLocation, zLocation;  ///< Moving
  std::string xCoordinate, yCoordinate, zCoordinate;            ///< Moving
};

struct PathWrapSpec {
  std::string wrapObject;
  std::string method = "hybrid";
  int rangeBegin = -1, rangeEnd = -1;  ///< 1-based path point range, -1 for all
};

struct PathSpec {
  std::vector<PathPointSpec> points;
  std::vector<PathWrapSpec> wraps;
};

/// A Hill-type muscle (Millard2012EquilibriumMuscle or Thelen2003Muscle) with its path: its Hill
/// parameters and its Millard2012 curve parameters (OpenSim's defaults where the file has none).
struct MuscleSpec {
  std::string name;
  std::string type;
  MuscleParameters parameters;
  MillardCurveParameters curveParameters;
  bool appliesForce = true;
  PathSpec path;
  SourceRef source;
};

/// Blankevoort1991Ligament on a path.
struct LigamentSpec {
  std::string name;
  double linearStiffness = 0, slackLength = 0, transitionStrain = 0.06, dampingCoefficient = 0.003;
  bool appliesForce = true;
  PathSpec path;
  SourceRef source;
};

/// Smith2018ContactMesh: a triangle mesh fixed on a frame, with elastic layer properties.
struct ContactMeshSpec {
  std::string name;
  std::string frame;
  Vec3 translation = Vec3::Zero(), orientation = Vec3::Zero();
  std::string meshFile;       ///< resolved path when the file exists, else as written
  std::string meshBackFile;   ///< optional bone back mesh (variable thickness)
  double elasticModulus = 0, poissonsRatio = 0, thickness = 0;
  bool useVariableThickness = false;          ///< thickness from the back mesh (use_variable_thickness)
  double minThickness = 0, maxThickness = 0;  ///< bounds of the variable thickness
  bool meshFound = false;
  bool meshBackFound = false;  ///< meshBackFile given and found
  /// The meshes as io/ read them (null when the file is missing): compile() builds the contact
  /// meshes from these and reads no files itself.
  std::shared_ptr<const TriangleMesh> mesh, backMesh;
  SourceRef source;
};

/// Smith2018ArticularContactForce between a target and a casting mesh.
struct ContactForceSpec {
  std::string name;
  std::string targetMesh, castingMesh;
  double minProximity = 0, maxProximity = 0.01;
  std::string formulation = "linear";  ///< elastic_foundation_formulation
  bool useLumpedModel = true;
  bool appliesForce = true;
  SourceRef source;
};

/// SpringGeneralizedForce: -stiffness (q - rest_length) - viscosity qdot on one coordinate.
struct SpringGeneralizedForceSpec {
  std::string name;
  std::string coordinate;
  double stiffness = 0, restLength = 0, viscosity = 0;
  bool appliesForce = true;
};

/// CoordinateActuator: optimal_force × control on one coordinate (reserves, residuals).
struct CoordinateActuatorSpec {
  std::string name;
  std::string coordinate;
  double optimalForce = 1, minControl = -1e9, maxControl = 1e9;
  bool appliesForce = true;
};

/// A whole model as read from a file.
struct ModelSpec {
  std::string name;
  std::string file;        ///< the .osim it was read from
  int openSimVersion = 0;  ///< Version attribute of <OpenSimDocument> (e.g. 30000, 40000), 0 when unknown
  std::string geometryDir; ///< where meshes were looked up
  Vec3 gravity{0, -9.80665, 0};
  std::vector<BodySpec> bodies;  ///< ground is implicit and not listed
  std::vector<FrameSpec> frames;
  std::vector<JointSpec> joints;
  std::vector<CoordinateSpec> coordinates;  ///< in joint order
  std::vector<CouplerConstraintSpec> couplers;
  std::vector<MarkerSpec> markers;
  std::vector<WrapObjectSpec> wrapObjects;
  std::vector<MuscleSpec> muscles;
  std::vector<LigamentSpec> ligaments;
  std::vector<ContactMeshSpec> contactMeshes;
  std::vector<ContactForceSpec> contacts;
  std::vector<SpringGeneralizedForceSpec> springs;
  std::vector<CoordinateActuatorSpec> actuators;
  std::vector<std::string> warnings;  ///< non-fatal findings of the reader (unknown display elements, missing display meshes)
};

}  // namespace myoknee::model
