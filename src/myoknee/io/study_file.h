// The study file (docs/file-formats.md, "Study file"): an XML document of subjects, trials and
// model variants, read into study::StudySpec.
#pragma once

#include "myoknee/study/study_spec.h"

#include <string>

namespace myoknee::io {

/// Reads a study file. Relative paths are resolved against the study's root (`root` attribute of
/// <Study>, itself relative to the file's folder; `rootOverride`, when not empty, replaces it),
/// except those starting with ./ or ../, which are relative to the study file's folder. Throws
/// InputError (file, element and line, what was expected) for an unknown element or attribute, a
/// missing required attribute, a bad number, a duplicate name, a subject naming an unknown variant
/// or model, or a file that does not exist.
study::StudySpec readStudyFile(const std::string& path, const std::string& rootOverride = "");

}  // namespace myoknee::io
