// What a knee graft made (mechanics::graftKnee) in plain data, for the writer that puts it into
// the target's own .osim (io::writeGraftedOsim): the grafted model, which of its elements came
// from which template element, what was removed from the target, and the meshes to write.
#pragma once

#include "myoknee/model/spec.h"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace myoknee::model {

/// One element of the grafted model made from a template element (the writer copies the
/// template's XML element and writes the grafted values over it).
struct GraftedElement {
  enum class Kind { Body, Frame, Joint, WrapObject, Ligament, Spring, ContactMesh, ContactForce };
  Kind kind = Kind::Body;
  std::string templateName;  ///< the element in the template (a frame by its spec name)
  std::string name;          ///< the element in the grafted model
  std::string owner;         ///< WrapObject and Frame: the target body that holds it (spec name)
  std::string replaces;      ///< Body and Joint: the target element whose place it takes ("" = none)
};

/// A mesh the grafted model references, to be written beside it (in <dir>/Geometry/).
struct GraftMeshFile {
  std::string file;  ///< bare file name, as the model references it
  std::shared_ptr<const TriangleMesh> mesh;  ///< in metres
};

/// A muscle of the target whose knee insertion was moved onto the grafted patella.
struct ReattachedMuscle {
  std::string name;
  std::string templateMuscle;
  double oldTendonSlackLength = 0, newTendonSlackLength = 0;  ///< [m]
  double oldLength = 0, newLength = 0;  ///< muscle–tendon length at the reference pose before/after [m]
};

struct KneeGraftSpec {
  ModelSpec model;  ///< the target with the template's knee (spec names, SI)
  std::string templateFile, targetFile;
  std::string templateSide, targetSide;  ///< "r" or "l"
  std::vector<GraftedElement> added;
  /// Target elements removed: the knee's joints and their coordinates, couplers on those, and the
  /// knee's own ligaments, springs, contacts, contact meshes, frames (spec names) and wrap objects.
  std::vector<std::string> removedJoints, removedCouplers, removedWrapObjects, removedCoordinates;
  std::vector<std::string> removedLigaments, removedSprings, removedContacts, removedContactMeshes, removedFrames;
  /// Target markers on the replaced patella, carried onto the grafted one (same place in the femur
  /// at the two reference poses).
  std::vector<std::string> movedMarkers;
  std::string replacedBody;  ///< the target body the template's patella replaces ("" when added)
  /// Coordinate references of target elements renamed (a knee reserve on the old flexion coordinate).
  std::vector<std::pair<std::string, std::string>> renamedCoordinates;
  std::vector<ReattachedMuscle> reattachedMuscles;
  std::vector<GraftMeshFile> meshFiles;
  std::vector<std::string> notes;  ///< what the graft did, one line each (for the log and the file)
};

}  // namespace myoknee::model
