// The compiled, immutable model (DESIGN habit 1): built once by compile() from a ModelSpec,
// shared read-only by every thread. Per-thread mutable state lives in Data (model/data.h).
#pragma once

#include "myoknee/model/contact_mesh.h"
#include "myoknee/model/custom_joint_mobilizer.h"
#include "myoknee/model/function.h"
#include "myoknee/model/ids.h"
#include "myoknee/model/path.h"
#include "myoknee/model/spec.h"
#include "myoknee/model/tissue_parameters.h"

#include <Simbody.h>

#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace myoknee::model {

/// A generalized coordinate as the model uses it.
struct Coordinate {
  std::string name;
  std::string joint;
  MotionType motionType = MotionType::Rotational;
  /// OpenSim 4's type, derived from the joint's axes (CoordinateSpec::opensim4MotionType); used
  /// only where files follow OpenSim 4's degrees rule (io/opensim_labels.h).
  MotionType opensim4MotionType = MotionType::Rotational;
  SimTK::QIndex q;        ///< index into the Simbody State's q (and u: u = qdot for our mobilizers)
  double defaultValue = 0;
  double rangeMin = -1e9, rangeMax = 1e9;
  bool clamped = false, locked = false, prescribed = false;
  /// Set when another coordinate's value follows from this one through a coupler constraint.
  bool dependent = false;
};

/// dependent = scale · f(independent), OpenSim's CoordinateCouplerConstraint.
struct Coupler {
  std::string name;
  CoordinateId independent, dependent;
  std::shared_ptr<const Function1D> function;
  double scale = 1.0;
};

struct Body {
  std::string name;
  SimTK::MobilizedBodyIndex mobod;
  double mass = 0;
  SimTK::Vec3 massCenter{0};  ///< in the body frame
};

struct Marker {
  std::string name;
  BodyId body;
  SimTK::Vec3 p_BM{0};  ///< marker location in its body frame
  bool fixed = false;
};

/// SpringGeneralizedForce compiled: τ = −k (q − q₀) − c q̇ on one coordinate.
struct Spring {
  std::string name;
  CoordinateId coordinate;
  double stiffness = 0, restLength = 0, viscosity = 0;
};

/// CoordinateActuator compiled (reserves, residuals): generalized force optimalForce × control on
/// one coordinate, control in [minControl, maxControl] (±infinity where the file gives none).
struct CoordinateActuator {
  std::string name;
  CoordinateId coordinate;
  double optimalForce = 1, minControl = -1e9, maxControl = 1e9;
};

/// Blankevoort1991Ligament compiled: parameters and path.
struct Ligament {
  std::string name;
  BlankevoortParameters parameters;
  GeometryPath path;
};

/// A contact mesh (Smith2018ContactMesh) on its body: X_BM is the mesh frame in the body frame.
struct ContactMeshOnBody {
  ContactMesh mesh;
  BodyId body;
  SimTK::Transform X_BM;
};

/// Smith2018ArticularContactForce compiled: the pair's parameters and its two meshes (indices
/// into Model::contactMeshes()).
struct Contact {
  ContactPairParameters parameters;
  int castingMesh = -1, targetMesh = -1;
};

/// What compile() builds besides the multibody system.
struct CompileOptions {
  /// Read the contact meshes (and back meshes) and compile the contact pairs. A contact mesh
  /// whose file is missing is then an InputError. False skips every contact, for stages that do
  /// not need it or models whose meshes are missing (jam-walking's lenhart2015).
  bool contact = true;
  /// The CustomJoint mobilizers' bias acceleration: FunctionBased (OpenSim's, the default) or
  /// Exact, which corrects it for joints whose rotations follow one coordinate through functions
  /// (model/custom_joint_mobilizer.h says what and by how much).
  CustomJointBias customJointBias = CustomJointBias::FunctionBased;
  static CompileOptions withoutContact() {
    CompileOptions o;
    o.contact = false;
    return o;
  }
};

class Model;
std::unique_ptr<const Model> compile(const ModelSpec& spec, const CompileOptions& options = {});
namespace detail {
class ModelCompiler;  // compile()'s stages (compile.cpp)
}

/// A muscle's path and the MuscleSpec parameters the muscle stages need (SI units).
struct Muscle {
  std::string name;
  std::string type;
  MuscleParameters parameters;
  MillardCurveParameters curveParameters;
  bool appliesForce = true;
  GeometryPath path;
};

/// The immutable model. Not copyable (it owns the Simbody System).
class Model {
 public:
  Model() = default;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  const std::string& name() const { return name_; }
  const ModelSpec& spec() const { return spec_; }
  int numCoordinates() const { return static_cast<int>(coordinates_.size()); }
  int numBodies() const { return static_cast<int>(bodies_.size()); }
  int numMarkers() const { return static_cast<int>(markers_.size()); }
  int numMuscles() const { return static_cast<int>(muscles_.size()); }
  int numActuators() const { return static_cast<int>(actuators_.size()); }
  int numContacts() const { return static_cast<int>(contacts_.size()); }

  const std::vector<Coordinate>& coordinates() const { return coordinates_; }
  const Coordinate& coordinate(CoordinateId id) const { return coordinates_[id.value]; }
  const std::vector<Body>& bodies() const { return bodies_; }
  const Body& body(BodyId id) const { return bodies_[id.value]; }
  const std::vector<Marker>& markers() const { return markers_; }
  const Marker& marker(MarkerId id) const { return markers_[id.value]; }
  const std::vector<Coupler>& couplers() const { return couplers_; }
  const std::vector<Spring>& springs() const { return springs_; }
  /// The force-applying CoordinateActuators (those with appliesForce = false are left out).
  const std::vector<CoordinateActuator>& actuators() const { return actuators_; }
  const CoordinateActuator& actuator(ActuatorId id) const { return actuators_[id.value]; }
  const std::vector<Ligament>& ligaments() const { return ligaments_; }
  const std::vector<Muscle>& muscles() const { return muscles_; }
  const Muscle& muscle(MuscleId id) const { return muscles_[id.value]; }
  const std::vector<WrapObject>& wrapObjects() const { return wrapObjects_; }
  /// Contact meshes and pairs (empty when compiled without contact).
  const std::vector<ContactMeshOnBody>& contactMeshes() const { return contactMeshes_; }
  const std::vector<Contact>& contacts() const { return contacts_; }
  const Contact& contact(ContactId id) const { return contacts_[id.value]; }
  const SimTK::Vec3& gravity() const { return gravity_; }
  double totalMass() const;
  /// Findings of compile() that do not stop it (e.g. non-physical inertia used as given).
  const std::vector<std::string>& warnings() const { return warnings_; }

  /// Look-ups by name, built once at compile time (never in the per-frame loop).
  std::optional<CoordinateId> findCoordinate(const std::string& name) const;
  std::optional<BodyId> findBody(const std::string& name) const;
  std::optional<MarkerId> findMarker(const std::string& name) const;
  /// As find*, but throw InputError naming `context` (e.g. the file that asked) when absent.
  CoordinateId requireCoordinate(const std::string& name, const std::string& context) const;
  BodyId requireBody(const std::string& name, const std::string& context) const;

  const SimTK::MultibodySystem& system() const { return *system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return *matter_; }
  /// The default state after realizing Topology (Data copies it).
  const SimTK::State& defaultState() const { return defaultState_; }

 private:
  friend class detail::ModelCompiler;

  std::string name_;
  ModelSpec spec_;
  std::unique_ptr<SimTK::MultibodySystem> system_;
  std::unique_ptr<SimTK::SimbodyMatterSubsystem> matter_;
  std::unique_ptr<SimTK::GeneralForceSubsystem> forces_;
  SimTK::State defaultState_;
  SimTK::Vec3 gravity_{0, -9.80665, 0};

  std::vector<Coordinate> coordinates_;
  std::vector<Body> bodies_;
  std::vector<Marker> markers_;
  std::vector<Coupler> couplers_;
  std::vector<Spring> springs_;
  std::vector<CoordinateActuator> actuators_;
  std::vector<Ligament> ligaments_;
  std::vector<Muscle> muscles_;
  std::vector<WrapObject> wrapObjects_;
  std::vector<ContactMeshOnBody> contactMeshes_;
  std::vector<Contact> contacts_;
  std::unordered_map<std::string, int> coordinateIndex_, bodyIndex_, markerIndex_;
  std::vector<std::string> warnings_;
};

/// Validates a spec and builds the Model on Simbody: OpenSim CustomJoint as our own mobilizer with
/// the kinematics of MobilizedBody::FunctionBased (rotation axes first, then translations), WeldJoint as Weld,
/// PinJoint as Pin; body inertia shifted from the centre of mass to the body origin; markers and
/// springs resolved to ids. Throws InputError naming the element when the spec is inconsistent
/// (unknown frame or coordinate, a body with two parent joints, a loop, an unsupported function).
/// With options.contact, reads every contact mesh (io/mesh.h) and builds its BVH; a missing mesh
/// file is an InputError naming the mesh, the file and the model.
std::unique_ptr<const Model> compile(const ModelSpec& spec, const CompileOptions& options);

}  // namespace myoknee::model
