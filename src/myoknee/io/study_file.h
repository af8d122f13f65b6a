// The study file (docs/file-formats.md, "Study file"): an XML document of subjects, trials and
// model variants, read into io::StudySpec (io/study_spec.h). It reads and checks what the file
// itself says; what needs the solvers (a COMAKTool settings file's mapping) is checked by
// study::checkStudySettings before the study runs.
#pragma once

#include "myoknee/io/study_spec.h"

#include <string>

namespace myoknee::io {

/// Reads a study file. Relative paths are resolved against the study's root (`root` attribute of
/// <Study>, itself relative to the file's folder; `rootOverride`, when not empty, replaces it),
/// except those starting with ./ or ../, which are relative to the study file's folder. Throws
/// InputError (file, element and line, what was expected) for an unknown element or attribute, a
/// missing required attribute, a bad number, a duplicate name, a subject naming an unknown variant
/// or model, a file that does not exist, or a comak_settings file that io::readComakSettings rejects.
StudySpec readStudyFile(const std::string& path, const std::string& rootOverride = "");

}  // namespace myoknee::io
