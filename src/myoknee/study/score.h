// Scores of an estimated series against a measured one (issue 4; seed paper Sec. 2.5: "RMSE and
// coefficient of determination (R2) between experimental and estimated muscle excitation, joint
// moments, and JCF … for the first and second peaks of the JCF, as well as the whole stance").
//
// Over n aligned samples e_k (estimate) and m_k (measured, the reference):
//     RMSE       = √( Σ (e_k − m_k)² / n )                       [units of the series]
//     R²         = 1 − Σ (e_k − m_k)² / Σ (m_k − m̄)²             coefficient of determination
//     Pearson R² = ( Σ (e_k − ē)(m_k − m̄) )² / ( Σ (e_k − ē)² Σ (m_k − m̄)² )
// The seed paper names the coefficient of determination; biomechanics papers (and CEINMS users)
// often report the squared Pearson correlation under the same name, so both are given: R² can be
// negative (an estimate worse than the reference's mean) and penalises offsets and gains, Pearson
// R² sees only the shape. Either is NaN when its denominator is zero (a constant series).
//
// Alignment: in time, the estimate is interpolated linearly onto the reference times that lie in
// the overlap of both time ranges; in percent, both series are resampled linearly onto 101 points
// (0 % = first frame, 100 % = last frame of each series). Percent of an aligned sample is
// 100·(t − t_first)/(t_last − t_first) over the aligned samples.
//
// A peak window [from %, to %] (e.g. 0–50 and 50–100 for the first and second peak of a walking
// contact force) selects the aligned samples with from ≤ percent ≤ to; there the peak is the
// largest reference value (compressive forces are positive), with its time and percent, the
// estimate at that sample and the error estimate − reference; RMSE and R² over the window too.
#pragma once

#include "myoknee/io/table.h"

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace myoknee::study {

enum class Alignment { Time, Percent };

/// RMSE and R² over a set of aligned samples.
struct FitScore {
  int samples = 0;
  double rmse = 0;
  double r2 = 0;         ///< coefficient of determination 1 − SSres/SStot (NaN if SStot = 0)
  double pearsonR2 = 0;  ///< squared Pearson correlation (NaN if either series is constant)
};

/// A peak window in percent of the aligned series: from ≤ percent ≤ to.
struct PeakWindow {
  double fromPercent = 0, toPercent = 100;
};

struct PeakScore {
  PeakWindow window;
  FitScore fit;                   ///< over the window's samples
  double referencePeak = 0;       ///< largest reference value in the window
  double peakTime = 0;            ///< its time (or the reference's percent column) …
  double peakPercent = 0;         ///< … and its percent of the aligned series
  double estimateAtPeak = 0;      ///< the estimate at the same sample
  double errorAtPeak = 0;         ///< estimateAtPeak − referencePeak
  double estimatePeak = 0;        ///< the estimate's own largest value in the window …
  double estimatePeakPercent = 0; ///< … and its percent (a peak early or late shows here)
};

/// Two series on the same samples.
struct AlignedSeries {
  std::vector<double> time;     ///< reference times (Time) or the percent points (Percent)
  std::vector<double> percent;  ///< 0 … 100 over the aligned samples
  Eigen::VectorXd estimate, reference;
};

/// Aligns in time: the estimate interpolated linearly at each reference time inside the overlap
/// [max(first times), min(last times)] (1e-6 s slack, for times written with few digits). Times must be increasing. Fewer than two
/// aligned samples is an empty result (the caller reports it).
AlignedSeries alignInTime(const std::vector<double>& estimateTime, const Eigen::Ref<const Eigen::VectorXd>& estimate,
                          const std::vector<double>& referenceTime, const Eigen::Ref<const Eigen::VectorXd>& reference);

/// Aligns in percent of each series: both resampled linearly onto `points` equally spaced
/// points, 0 % at the first and 100 % at the last sample of each.
AlignedSeries alignInPercent(const std::vector<double>& estimateTime, const Eigen::Ref<const Eigen::VectorXd>& estimate,
                             const std::vector<double>& referenceTime, const Eigen::Ref<const Eigen::VectorXd>& reference,
                             int points = 101);

/// RMSE, R² and Pearson R² of `estimate` against `reference` (same length, ≥ 1 sample).
FitScore calcFit(const Eigen::Ref<const Eigen::VectorXd>& estimate, const Eigen::Ref<const Eigen::VectorXd>& reference);

/// The peak of one window; a window without samples has fit.samples = 0 and NaN values.
PeakScore calcPeak(const AlignedSeries& s, const PeakWindow& w);

/// Score of one estimate column against one reference column.
struct ColumnScore {
  std::string estimate, reference;  ///< column labels
  PeakScore whole;               ///< the window 0–100 %: the whole aligned series and its peak
  std::vector<PeakScore> peaks;  ///< one per ScoreSettings::peakWindows
};

struct ScoreSettings {
  Alignment alignment = Alignment::Time;
  std::vector<PeakWindow> peakWindows;  ///< none: the whole window only
  double estimateScale = 1;             ///< the estimate is multiplied by this before scoring
  int percentPoints = 101;
  int minSamples = 2;                   ///< fewer aligned samples is an InputError (`score` asks 10)
};

/// Whether a table's first column is percent rather than time (its label holds "percent", or
/// is "%" or "pct"), as the ps eTibia files' is.
bool hasPercentColumn(const io::Table& table);

/// Scores each (estimate label, reference label) pair. Throws InputError (file, column, what was
/// expected) for an unknown column, a NaN or infinite value in a scored column, fewer than
/// settings.minSamples aligned samples (little or no overlap in time; the message says when a
/// file's first column is percent), or a time column that is not increasing.
std::vector<ColumnScore> scoreColumns(const io::Table& estimate, const io::Table& reference,
                                      const std::vector<std::pair<std::string, std::string>>& columns,
                                      const ScoreSettings& settings);

/// Parses "0-50,50-100" into peak windows; throws InputError naming `what` for anything else
/// (from < to, both in [0, 100]).
std::vector<PeakWindow> parsePeakWindows(const std::string& text, const std::string& what);

/// The scores as a table: one row per column pair (and per peak window), CSV with a header row.
std::string scoresToCsv(const std::vector<ColumnScore>& scores);

/// The same rows as fixed-width text for a terminal (fewer digits).
std::string scoresToText(const std::vector<ColumnScore>& scores);

}  // namespace myoknee::study
