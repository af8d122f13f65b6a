// What a model holds, counted per kind: the content of `myoknee inspect`, computed from a
// ModelSpec alone so that it can be tested without a file or a compiled Model.
#pragma once

#include "myoknee/model/spec.h"

#include <map>
#include <string>
#include <vector>

namespace myoknee::model {

/// Which side of the body a name belongs to, from its '_'-separated words: a word "r" is the
/// right side, "l" the left (knee_flex_r, pf_l_tx, knee_angle_r_beta).
enum class Side { Right, Left, None };
Side sideOf(const std::string& name);

/// True for the coordinates of the 12-DoF knee: names starting with "knee_" (tibiofemoral) or
/// "pf_" (patellofemoral). A 1-DoF knee (knee_angle_r) matches too.
bool isKneeCoordinate(const std::string& name);

/// One coordinate as the report lists it.
struct CoordinateSummary {
  std::string name;
  std::string joint;
  MotionType motionType = MotionType::Rotational;
  double rangeMin = 0, rangeMax = 0;  ///< SI (rad or m), as in the spec
  double defaultValue = 0;
  bool locked = false, clamped = false, prescribed = false;
  bool coupled = false;                ///< the dependent coordinate of an enabled coupler
  Side side = Side::None;
};

/// One contact mesh: the file it names and whether the reader found it.
struct ContactMeshSummary {
  std::string name, frame, file;
  bool found = false;
  std::string backFile;   ///< empty when the mesh has no back (bone) mesh
  bool backFound = false;
};

/// One articular contact force between two contact meshes.
struct ContactPairSummary {
  std::string name, targetMesh, castingMesh;
  std::string formulation;  ///< "linear" or "nonlinear" elastic foundation
  bool appliesForce = true;
};

/// Counts per kind of everything a ModelSpec holds, with the lists a reader of the report needs
/// (knee coordinates, contact meshes and their files). Type maps use OpenSim's type names.
struct ModelSummary {
  std::string name, file;
  int openSimVersion = 0;  ///< the OpenSimDocument Version, 0 when unknown
  double bodyMass = 0;     ///< sum of the bodies' masses, kg

  int bodies = 0, frames = 0;
  std::map<std::string, int> jointsByType;     ///< "CustomJoint", "WeldJoint", "PinJoint"
  std::vector<CoordinateSummary> coordinates;  ///< every coordinate, in spec order
  std::map<std::string, int> coordinatesByMotionType;  ///< "rotational", "translational", "coupled"
  int locked = 0, clamped = 0, prescribed = 0, coupled = 0;
  std::vector<std::string> kneeCoordinates;       ///< isKneeCoordinate(), in spec order
  int kneeCoordinatesRight = 0, kneeCoordinatesLeft = 0;

  int couplers = 0, couplersDisabled = 0;
  std::vector<std::string> couplerNames;  ///< "dependent = f(independent)" of each coupler

  std::map<std::string, int> musclesByType;  ///< "Millard2012EquilibriumMuscle", "Thelen2003Muscle"
  int muscles = 0, musclesDisabled = 0;
  int ligaments = 0, ligamentsDisabled = 0;
  std::vector<ContactMeshSummary> contactMeshes;
  int contactMeshesMissing = 0;
  std::vector<ContactPairSummary> contacts;
  int springs = 0, actuators = 0, markers = 0;
  std::map<std::string, int> wrapObjectsByType;  ///< "WrapEllipsoid", "WrapCylinder", ...
  int wrapObjects = 0;

  /// Findings about the spec that are not errors yet but will be for some stage, e.g. a contact
  /// mesh file that was not found ("contact mesh 'femur_cartilage': file ... not found; contact
  /// 'tf_contact' cannot be computed").
  std::vector<std::string> findings;
};

/// Counts what `spec` holds.
ModelSummary summarize(const ModelSpec& spec);

/// OpenSim's type names of the spec's enums, as the report prints them.
const char* jointTypeName(JointType type);
const char* motionTypeName(MotionType type);
const char* wrapObjectTypeName(WrapObjectSpec::Kind kind);

}  // namespace myoknee::model
