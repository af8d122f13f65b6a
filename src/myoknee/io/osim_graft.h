// Writing a grafted knee (mechanics::graftKnee, model/knee_graft_spec.h) into the target model's
// own .osim.
#pragma once

#include "myoknee/model/knee_graft_spec.h"

#include <string>

namespace myoknee::io {

/// Writes graft.targetFile with the graft applied, as an OpenSim 4 document (a 3.x target is first
/// rewritten as writeOsimAsOpenSim4 does), atomically to `outputPath`:
///  * the target's removed elements (graft.removed*: the knee and patella joints, couplers, the
///    knee's ligaments, springs, contacts, contact meshes, frames, wrap objects) and its patella body
///    are taken out;
///  * each added element is the template's own XML element (graft.templateFile, an OpenSim 4
///    document) copied with the graft's values written over it: names, frames and socket paths,
///    translations and orientations, coordinate defaults and ranges, joint axes, path points,
///    wrap object poses and sizes, slack lengths, mesh files (bare names: the meshes go in the
///    output's Geometry folder, written by the caller from graft.meshFiles);
///  * the re-attached muscles get their new path points, wraps and tendon slack length, the
///    patella's markers their new place, and actuators on the old knee flexion the new coordinate;
///  * display meshes of the target that are found where the target is are referenced by a path
///    relative to `modelFolder` (where the model will live; default: outputPath's folder), so they
///    resolve from there.
/// Everything else of the target stays as it was. `note` is a comment at the top. Throws
/// InputError naming the file and element when a template element is not in the template's XML.
void writeGraftedOsim(const model::KneeGraftSpec& graft, const std::string& note, const std::string& outputPath,
                      const std::string& modelFolder = "");

}  // namespace myoknee::io
