// A study's spec as study/ works with it: the plain structs io::readStudyFile fills
// (io/study_spec.h: subjects, trials, variants), named in this namespace, and what reading a study
// file does not check because it needs the solvers: checkStudySettings, which the runner calls
// before any run computes.
#pragma once

#include "myoknee/io/study_spec.h"

namespace myoknee::study {

using io::ContactReferenceSpec;
using io::Solver;
using io::StudySpec;
using io::SubjectSpec;
using io::TrialSpec;
using io::VariantSpec;
using io::defaultActivationDynamics;

/// Checks what the solvers must accept of the study's settings before any run computes: each
/// variant's COMAKTool settings file is mapped onto a COMAK run (solve::mapComakToolSettings).
/// Throws InputError naming the study file, the variant and its comak_settings attribute as
/// written, with the mapping's message (e.g. replace_force_set true with a force_set_file).
void checkStudySettings(const StudySpec& spec);

}  // namespace myoknee::study
