// The study's tidy score table (scores.csv): one row per subject × trial × variant × quantity ×
// item × window × metric, as pandas and R read it.
//
//     subject,trial,variant,quantity,item,window,metric,value
//     ps,ss1,so_1dof,contact_force,total,whole,rmse_bw,0.31
//
// quantity ∈ {excitation, moment, contact_force}; item is a muscle, a coordinate or
// total|medial|lateral; window ∈ {whole, first_peak, second_peak}; metric ∈ {rmse, rmse_bw, r2,
// peak_error, peak_estimate, peak_reference}. A value may be NaN (written "nan" or "NaN", or
// left empty): a score that could not be computed, e.g. a failed trial; the statistics treat it
// as a missing cell.
#pragma once

#include <string>
#include <vector>

namespace myoknee::io {

struct ScoreRow {
  std::string subject, trial, variant, quantity, item, window, metric;
  double value = 0;
  int line = 0;  ///< line in the file (1-based), for messages
};

struct ScoreTable {
  std::vector<ScoreRow> rows;
  std::string source;
};

/// The quantities, windows and metrics the table may hold (in the order reports show them).
const std::vector<std::string>& scoreQuantities();
const std::vector<std::string>& scoreWindows();
const std::vector<std::string>& scoreMetrics();

/// Reads scores.csv. Throws InputError (file, line, what was expected) for a header other than
/// the one above, a row without exactly eight fields, an empty name field, a quantity, window or
/// metric outside the lists above, a value that is not a number (empty and nan are NaN), an
/// infinite value, or a row whose seven keys repeat an earlier row's (naming both lines).
ScoreTable readScoreTable(const std::string& path);

/// Writes the table with the header above, values in shortest round-trip form (NaN as "nan"),
/// atomically. Throws InputError for a name holding a comma, quote or line end.
void writeScoreTable(const ScoreTable& table, const std::string& path);

}  // namespace myoknee::io
