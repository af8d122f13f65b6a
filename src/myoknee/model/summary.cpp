// summarize(): counts per kind of a ModelSpec, for `myoknee inspect`.
#include "myoknee/model/summary.h"

#include <algorithm>
#include <set>

namespace myoknee::model {

Side sideOf(const std::string& name) {
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t end = std::min(name.find('_', start), name.size());
    const std::string word = name.substr(start, end - start);
    if (word == "r") return Side::Right;
    if (word == "l") return Side::Left;
    start = end + 1;
  }
  return Side::None;
}

bool isKneeCoordinate(const std::string& name) { return name.rfind("knee_", 0) == 0 || name.rfind("pf_", 0) == 0; }

const char* jointTypeName(JointType type) {
  switch (type) {
    case JointType::Custom: return "CustomJoint";
    case JointType::Weld: return "WeldJoint";
    case JointType::Pin: return "PinJoint";
  }
  return "?";
}

const char* motionTypeName(MotionType type) {
  switch (type) {
    case MotionType::Rotational: return "rotational";
    case MotionType::Translational: return "translational";
    case MotionType::Coupled: return "coupled";
  }
  return "?";
}

const char* wrapObjectTypeName(WrapObjectSpec::Kind kind) {
  switch (kind) {
    case WrapObjectSpec::Kind::Ellipsoid: return "WrapEllipsoid";
    case WrapObjectSpec::Kind::Cylinder: return "WrapCylinder";
    case WrapObjectSpec::Kind::Sphere: return "WrapSphere";
    case WrapObjectSpec::Kind::Torus: return "WrapTorus";
  }
  return "?";
}

ModelSummary summarize(const ModelSpec& spec) {
  ModelSummary s;
  s.name = spec.name;
  s.file = spec.file;
  s.openSimVersion = spec.openSimVersion;

  // Skeleton: bodies, frames, joints.
  s.bodies = static_cast<int>(spec.bodies.size());
  for (const auto& b : spec.bodies) s.bodyMass += b.mass;
  s.frames = static_cast<int>(spec.frames.size());
  for (const auto& j : spec.joints) ++s.jointsByType[jointTypeName(j.type)];

  // Couplers first: they decide which coordinates are coupled.
  std::set<std::string> dependent;
  for (const auto& c : spec.couplers) {
    ++s.couplers;
    if (!c.enabled) {
      ++s.couplersDisabled;
    } else {
      dependent.insert(c.dependentCoordinate);
    }
    std::string independent;
    for (const auto& i : c.independentCoordinates) independent += (independent.empty() ? "" : ", ") + i;
    s.couplerNames.push_back(c.name + ": " + c.dependentCoordinate + " = f(" + independent + ")" +
                             (c.enabled ? "" : " (disabled)"));
  }

  // Coordinates with their flags; the knee's listed apart.
  for (const auto& c : spec.coordinates) {
    CoordinateSummary cs;
    cs.name = c.name;
    cs.joint = c.joint;
    cs.motionType = c.motionType;
    cs.rangeMin = c.rangeMin;
    cs.rangeMax = c.rangeMax;
    cs.defaultValue = c.defaultValue;
    cs.locked = c.locked;
    cs.clamped = c.clamped;
    cs.prescribed = c.prescribed;
    cs.coupled = dependent.count(c.name) > 0;
    cs.side = sideOf(c.name);
    ++s.coordinatesByMotionType[motionTypeName(c.motionType)];
    s.locked += cs.locked;
    s.clamped += cs.clamped;
    s.prescribed += cs.prescribed;
    s.coupled += cs.coupled;
    if (isKneeCoordinate(c.name)) {
      s.kneeCoordinates.push_back(c.name);
      s.kneeCoordinatesRight += cs.side == Side::Right;
      s.kneeCoordinatesLeft += cs.side == Side::Left;
    }
    s.coordinates.push_back(std::move(cs));
  }

  // Force elements.
  for (const auto& m : spec.muscles) {
    ++s.muscles;
    ++s.musclesByType[m.type];
    s.musclesDisabled += !m.appliesForce;
  }
  s.ligaments = static_cast<int>(spec.ligaments.size());
  for (const auto& l : spec.ligaments) s.ligamentsDisabled += !l.appliesForce;
  for (const auto& m : spec.contactMeshes) {
    s.contactMeshes.push_back({m.name, m.frame, m.meshFile, m.meshFound, m.meshBackFile, m.meshBackFound});
    s.contactMeshesMissing += !m.meshFound;
  }
  for (const auto& c : spec.contacts)
    s.contacts.push_back({c.name, c.targetMesh, c.castingMesh, c.formulation, c.appliesForce});
  s.springs = static_cast<int>(spec.springs.size());
  s.actuators = static_cast<int>(spec.actuators.size());
  s.markers = static_cast<int>(spec.markers.size());
  for (const auto& w : spec.wrapObjects) ++s.wrapObjectsByType[wrapObjectTypeName(w.kind)];
  s.wrapObjects = static_cast<int>(spec.wrapObjects.size());

  // Missing contact meshes, and the contacts that cannot be computed without them.
  for (const auto& m : spec.contactMeshes) {
    auto usersOf = [&spec](const std::string& mesh) {
      std::string users;
      for (const auto& c : spec.contacts)
        if (c.targetMesh == mesh || c.castingMesh == mesh) users += (users.empty() ? "'" : ", '") + c.name + "'";
      return users;
    };
    if (!m.meshFound) {
      const std::string users = usersOf(m.name);
      s.findings.push_back("contact mesh '" + m.name + "': file '" + m.meshFile +
                           "' not found beside the model or in its Geometry folder" +
                           (users.empty() ? std::string("; no contact uses it")
                                          : "; contact " + users + " cannot be computed"));
    }
    if (!m.meshBackFile.empty() && !m.meshBackFound)
      s.findings.push_back("contact mesh '" + m.name + "': back mesh file '" + m.meshBackFile +
                           "' not found beside the model or in its Geometry folder");
  }
  return s;
}

}  // namespace myoknee::model
