// Readers of the CEINMS files: the tab-separated data files ("datacolumns N / datarows M", a
// label row "time …", numeric rows; also a label row with no header, as in CEINMS's output
// .csv files), the subject XML (mtuDefault, mtuSet, dofSet) and the excitation generator XML,
// both its 2013 form (<experimental>/<mapping><emg operation="assign|mean|nil">/<output>) and its
// later form (<inputSignals>/<mapping><excitation id><input weight>). Formats: ceinms.md §8.
#pragma once

#include "myoknee/io/table.h"

#include <string>
#include <vector>

namespace myoknee::io {

/// Reads a CEINMS data file. Throws InputError (file, line, what) on a malformed header, a row
/// with the wrong number of fields, a non-numeric or non-finite value, or a row count that
/// disagrees with "datarows".
/// The result is an io::Table like any other time series (labels without the time column).
Table readCeinmsTable(const std::string& path);

/// A curve of the subject's mtuDefault.
struct CeinmsCurveSpec {
  std::string name;  ///< activeForceLength | passiveForceLength | forceVelocity | tendonForceStrain
  std::vector<double> x, y;
};

/// One MTU of the subject (angles converted to radians).
struct CeinmsMtuSpec {
  std::string name;
  double c1 = 0, c2 = 0, shapeFactor = 0;
  double optimalFibreLength = 0, pennationAngle = 0, tendonSlackLength = 0;
  double maxIsometricForce = 0, strengthCoefficient = 1;
  double maxContractionVelocity = 10, damping = -1, emDelay = -1;  ///< −1: take mtuDefault's
};

struct CeinmsDofSpec {
  std::string name;
  std::vector<std::string> mtuNames;
};

struct CeinmsSubject {
  double emDelay = 0, percentageChange = 0.15, damping = 0.1;
  std::vector<CeinmsCurveSpec> curves;
  std::vector<CeinmsMtuSpec> mtus;
  std::vector<CeinmsDofSpec> dofs;
};

/// Reads a subject XML. pennationAngle is in degrees when unit="deg" or, for the older files that
/// carry no unit (the 2013 test subjects, whose values are clearly degrees), when `anglesInDegrees`.
CeinmsSubject readCeinmsSubject(const std::string& path, bool anglesInDegrees = false);

/// A linear map from input signals (EMG channels) to MTU excitations: e_j = Σ w·s_k.
struct CeinmsExcitationMap {
  std::vector<std::string> inputs;   ///< signal names
  std::vector<std::string> outputs;  ///< MTU names, in the generator's order
  struct Term { int input; double weight; };
  std::vector<std::vector<Term>> terms;  ///< per output; empty = no EMG
};

/// Reads an excitation generator XML (either form). In the 2013 form an output without a
/// <mapping> entry takes the input of the same name ("assign" by name); one with neither is an error.
CeinmsExcitationMap readCeinmsExcitationMap(const std::string& path);

}  // namespace myoknee::io
