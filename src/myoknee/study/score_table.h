// The study's tidy score table (scores.csv): one row per observation, read directly by pandas
// and R, the input of the statistics and the report. Header, exactly:
//
//     subject,trial,variant,quantity,item,window,metric,value
//
// quantity ∈ {excitation, moment, contact_force}; item: a muscle, a coordinate, or total | medial |
// lateral; window ∈ {whole, first_peak, second_peak}; metric ∈ {rmse, rmse_bw, r2, peak_error,
// peak_estimate, peak_reference} (rmse in N, N·m or unitless for excitations; rmse_bw for contact
// forces). Values are written in shortest round-trip form, so a table read back is the same numbers.
#pragma once

#include <string>
#include <vector>

namespace myoknee::study {

struct ScoreRow {
  std::string subject, trial, variant, quantity, item, window, metric;
  double value = 0;
};

/// The header line (without newline).
const char* scoreCsvHeader();

/// The rows as CSV text, header first.
std::string scoreRowsToCsv(const std::vector<ScoreRow>& rows);

/// Reads a score table. Throws InputError (file, line, what was expected) for a wrong header, a
/// row without 8 fields, or a value that is not a number.
std::vector<ScoreRow> readScoreCsv(const std::string& path);

}  // namespace myoknee::study
