// The files of a study's output folder that the report reads (the layout `myoknee study` writes):
//
//   STUDY_OUT/scores.csv                                   the tidy score table (io/score_table.h)
//   STUDY_OUT/<subject>/<trial>/<variant>/<quantity>_estimate.sto   quantity ∈ contact_force,
//   STUDY_OUT/<subject>/<trial>/<variant>/<quantity>_reference.sto  excitation, moment; one
//                                         column per item (muscle, coordinate, total|medial|lateral)
//   STUDY_OUT/<subject>/<trial>/<variant>/convergence.sto  per frame: status (0 converged, else
//                                         the solver's failure code), iterations
//   STUDY_OUT/<subject>/<trial>/<variant>/cycle_kinematics.sto  a COMAK run's implant kinematics
//                                         over its gait cycles (study/cycle_kinematics.h), when written
//   STUDY_OUT/study.xml                    the copy of the study file the study wrote (its
//                                         settings), shown as it is
//
// A series pair is taken when both files exist; a missing reference (e.g. no in vivo data for a
// trial) leaves the estimate out of the comparison figures, and is listed. Only these files are
// read (the report is shared: no other file of the folder is embedded), and a symbolic link that
// leads out of the study folder is never followed (noted instead).
#pragma once

#include <string>
#include <vector>

namespace myoknee::report {

struct RunId {
  std::string subject, trial, variant;
  std::string name() const { return subject + "/" + trial + "/" + variant; }
};

struct SeriesFiles {
  RunId run;
  std::string quantity;
  std::string estimate, reference;  ///< paths; reference empty when absent
};

struct ConvergenceFile {
  RunId run;
  std::string path;
};

/// A run's cycle_kinematics.sto.
struct CycleKinematicsFile {
  RunId run;
  std::string path;
};

struct StudyFiles {
  std::string folder;
  std::string scores;  ///< path of scores.csv
  std::vector<SeriesFiles> series;
  std::vector<ConvergenceFile> convergence;
  std::vector<CycleKinematicsFile> cycleKinematics;
  std::vector<std::string> settings;  ///< the study's settings (its study.xml)
  std::vector<std::string> notes;     ///< links out of the folder that were not followed
};

/// The files of `folder` in the layout above, in name order (subject, trial, variant). Throws
/// InputError when the folder or its scores.csv does not exist, or scores.csv links out of it.
StudyFiles findStudyFiles(const std::string& folder);

}  // namespace myoknee::report
