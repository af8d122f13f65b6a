// CEINMS's run files (CEINMS HEAD's calibration.xsd and execution.xsd; ../shared/specs/ceinms.md
// §5, §6, §8): the calibration setup (<ceinmsCalibration>: subjectFile, excitationGeneratorFile,
// calibrationFile, outputSubjectFile), the calibration XML (<calibration>: simulatedAnnealing,
// NMSmodel, calibrationSteps with dofs, objective and parameterSet, trialSet), the execution setup
// (<ceinms>: subjectFile, inputDataFile, executionFile, excitationGeneratorFile, outputDirectory)
// and execution XML (<execution>: NMSmodel type openLoop | hybrid, tendon, activation; online |
// offline), the trials' inputData XMLs (lmt, moment-arm, excitation and external-torque files) and
// the tables they name, and the writer of a calibrated subject XML. Paths inside a file are
// resolved against that file's folder, as CEINMS resolves them. Unknown or unsupported settings
// are errors naming the element.
#pragma once

#include "myoknee/io/ceinms.h"

#include <string>
#include <vector>

namespace myoknee::io {

struct CeinmsCalibrationSetup {
  std::string subjectFile, excitationGeneratorFile, calibrationFile, outputSubjectFile;  ///< resolved paths
};

CeinmsCalibrationSetup readCeinmsCalibrationSetup(const std::string& path);

/// One <parameter> of a step's parameterSet.
struct CeinmsCalibrationParameter {
  std::string name;  ///< c1 | c2 | shapeFactor | optimalFibreLength | tendonSlackLength | strengthCoefficient
  enum class Assignment { global, single, muscleGroups } assignment = Assignment::single;
  std::vector<std::vector<std::string>> groups;  ///< muscleGroups: the <muscles> lists; single: an optional explicit list (one group)
  bool relative = false;  ///< relativeToSubjectValue (else absolute)
  double lower = 0, upper = 0;
};

struct CeinmsCalibrationStep {
  std::vector<std::string> dofs;
  std::vector<CeinmsCalibrationParameter> parameters;
};

struct CeinmsCalibrationSettings {
  // simulatedAnnealing (CEINMS's defaults where an element is absent)
  int noEpsilon = 4, NS = 15, NT = 5;
  double rt = 0.3, T = 20, epsilon = 1e-3;
  long maxNoEval = 200000;
  bool stiffTendon = true;  ///< NMSmodel/tendon: stiff (equilibriumElastic is not supported yet: an error)
  std::vector<CeinmsCalibrationStep> steps;
  std::vector<std::string> trialFiles;  ///< inputData XMLs, resolved
};

CeinmsCalibrationSettings readCeinmsCalibrationSettings(const std::string& path);

/// A trial's <inputData>: resolved paths; momentArms as (dof, file).
struct CeinmsInputData {
  std::string lmtFile, excitationsFile, externalTorquesFile;
  std::vector<std::pair<std::string, std::string>> momentArmsFiles;
};

CeinmsInputData readCeinmsInputData(const std::string& path);

/// The tables a trial's <inputData> names, read for the DoFs a run takes (their moment-arm files only).
struct CeinmsTrialTables {
  CeinmsInputData files;                    ///< the names they were read from
  Table lmt, excitations, externalTorques;  ///< muscleTendonLengthFile, excitationsFile (EMG), externalTorquesFile
  std::vector<std::string> momentArmFiles;  ///< per DoF asked for, in that order
  std::vector<Table> momentArms;            ///< per DoF asked for, in that order
};

/// Reads the lmt, excitation and external-torque tables and the moment-arm table of each of `dofs`
/// (readCeinmsTable; the last <momentArmsFile> of a DoF wins). Throws InputError naming `trial` and
/// <momentArmsFiles> for a DoF without a moment-arm file, or naming the file for a table
/// readCeinmsTable rejects. Checks nothing across the tables (muscle/ceinms_trial.h does).
CeinmsTrialTables readCeinmsTrialTables(const CeinmsInputData& input, const std::vector<std::string>& dofs, const std::string& trial);

/// CEINMS's execution setup (`CEINMS -S setup.xml`): resolved paths.
struct CeinmsExecutionSetup {
  std::string subjectFile, inputDataFile, executionFile, excitationGeneratorFile, outputDirectory;
};

CeinmsExecutionSetup readCeinmsExecutionSetup(const std::string& path);

/// CEINMS's execution XML. hybrid covers CEINMS's three presets (ceinms.md §6): EMG-assisted
/// (adjustMTUs = the MTUs with EMG, synthMTUs = the rest), hybrid (adjust empty, synth = the MTUs
/// without EMG) and static optimisation (synth = all). MTUs in neither list keep their EMG.
struct CeinmsExecution {
  enum class Type { openLoop, hybrid } type = Type::openLoop;
  double alpha = 1, beta = 0, gamma = 0;
  std::vector<std::string> synthMtus, adjustMtus;
  bool hasAnnealing = false;  ///< <algorithm><simulatedAnnealing> given (read, reported; we solve each frame by SQP)
  int noEpsilon = 4, NS = 15, NT = 5;
  double rt = 0.3, T = 20, epsilon = 1e-3;
  long maxNoEval = 200000;
  enum class Tendon { stiff, equilibriumElastic } tendon = Tendon::stiff;
  double tendonTolerance = 1e-6;  ///< equilibriumElastic <tolerance>, CEINMS's x-tolerance [m]: read, not used (ours is a force residual of 1e-9 N)
  bool online = true;             ///< <online/> (causal 15-point velocity spline) or <offline/> (whole-trial spline)
};

/// Reads an execution XML. Unsupported settings (integrationElastic tendon, piecewise activation,
/// offline hybrid, which CEINMS itself rejects) are errors naming the element.
CeinmsExecution readCeinmsExecution(const std::string& path);

/// The calibrated values of one MTU, written over the subject's.
struct CeinmsCalibratedMtu {
  std::string name;
  double c1 = 0, c2 = 0, shapeFactor = 0, optimalFibreLength = 0, tendonSlackLength = 0, strengthCoefficient = 1;
};

/// Writes `inputSubjectFile` with each listed MTU's values replaced and a <calibrationInfo>
/// naming the start subject and the calibration file, to `outputPath` atomically. Throws
/// InputError when an MTU is not in the subject.
void writeCalibratedCeinmsSubject(const std::string& inputSubjectFile, const std::vector<CeinmsCalibratedMtu>& mtus,
                                  const std::string& calibrationFile, const std::string& outputPath);

/// Writes a complete subject XML (mtuDefault with its curves, mtuSet, dofSet; pennation angles in
/// radians, unit="rad") atomically, as readCeinmsSubject reads it back and CEINMS reads it. A
/// <calibrationInfo> names `calibrationInfo` when not empty.
void writeCeinmsSubject(const CeinmsSubject& subject, const std::string& calibrationInfo, const std::string& outputPath);

}  // namespace myoknee::io
