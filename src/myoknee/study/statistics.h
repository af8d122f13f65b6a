// Statistics over a study's score table (io/score_table.h): per score (quantity × item × window ×
// metric), a one-way repeated-measures ANOVA over the model variants with the trials as the
// subjects, and paired t-tests between every pair of variants, Bonferroni-corrected.
//
// Cells: y_ij, trial i = 1..n (a subject's trial, "subject/trial"), variant j = 1..k.
//     SS_cond = n Σ_j (ȳ_.j − ȳ)²,  SS_subj = k Σ_i (ȳ_i. − ȳ)²,  SS_err = Σ_ij (y_ij − ȳ)² − SS_cond − SS_subj
//     df1 = k − 1, df2 = (k − 1)(n − 1),  F = (SS_cond/df1) / (SS_err/df2),  p = P(F(df1, df2) > F)
//     partial η² = SS_cond / (SS_cond + SS_err)
//     generalized η² = SS_cond / (SS_cond + SS_subj + SS_err)   (Olejnik & Algina 2003; Bakeman
//         2005: with one measured within-trial factor the subjects' variance stays in the
//         denominator, so it is comparable with between-subject designs)
// No sphericity correction (statsmodels' AnovaRM gives none either).
//
// Paired t-test of variants a, b (a before b in the table's order): d_i = y_ia − y_ib,
//     t = d̄ / (s_d/√n), df = n − 1, p = 2 P(T(df) > |t|), p_Bonferroni = min(1, m p) with
//     m = k(k − 1)/2 comparisons, 95 % CI of d̄: d̄ ± t_(0.975, n−1) s_d/√n (not widened by m).
// Per-variant summaries (for the report's bars): mean, SD and 95 % CI of the mean (t quantile).
//
// Missing cells: a trial that lacks a variant's row or has NaN there (a failed run) is dropped
// from that score's ANOVA, t-tests and summaries altogether (complete cases, listwise): AnovaRM
// needs a balanced table and this is how one gets one. The dropped trials are listed.
// Distributions: Boost.Math (fisher_f, students_t).
#pragma once

#include "myoknee/io/score_table.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace myoknee::study {

struct RmAnova {
  int n = 0, k = 0;  ///< trials (complete cases), variants
  double ssConditions = 0, ssSubjects = 0, ssError = 0;
  double df1 = 0, df2 = 0, F = 0, p = 0;
  double partialEta2 = 0, generalizedEta2 = 0;
};

struct PairedTest {
  std::string a, b;      ///< variants; the difference is a − b
  int n = 0;
  double meanDifference = 0, sdDifference = 0;
  double t = 0, df = 0, p = 0, pBonferroni = 0;
  double ciLow = 0, ciHigh = 0;  ///< confidence interval of the mean difference
};

struct VariantSummary {
  std::string variant;
  int n = 0;
  double mean = 0, sd = 0, ciLow = 0, ciHigh = 0;
};

struct ScoreKey {
  std::string quantity, item, window, metric;
};

struct ScoreStatistics {
  ScoreKey key;
  std::vector<std::string> variants;  ///< in the table's order of first appearance
  std::vector<std::string> trials;    ///< complete cases, "subject/trial"
  std::vector<std::string> excluded;  ///< trials dropped for a missing or NaN cell
  std::vector<VariantSummary> summaries;
  RmAnova anova;
  std::vector<PairedTest> pairs;      ///< (1,2), (1,3), …, (k−1,k)
};

struct StatisticsSettings {
  double confidence = 0.95;  ///< of the intervals
};

/// The ANOVA of `y` (rows: subjects, columns: conditions). With n < 2 or k < 2 the F, p and
/// effect sizes are NaN; SS_err = 0 gives F = ∞ (p = 0) or NaN (0/0), as statsmodels does.
RmAnova calcRmAnova(const Eigen::Ref<const Eigen::MatrixXd>& y);

/// The paired t-test of columns a and b of `y`, Bonferroni-corrected for `comparisons` tests.
/// With n < 2 everything but the mean difference is NaN.
PairedTest calcPairedTest(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b, int comparisons,
                          double confidence = 0.95);

/// Mean, SD and confidence interval of the mean of `x`.
VariantSummary calcSummary(const Eigen::Ref<const Eigen::VectorXd>& x, double confidence = 0.95);

/// Every score of the table (in the order of first appearance), its complete cases, ANOVA,
/// post-hoc tests and summaries.
std::vector<ScoreStatistics> calcStatistics(const io::ScoreTable& table, const StatisticsSettings& settings = {});

/// One CSV table: header
///   quantity,item,window,metric,test,variant_a,variant_b,n,excluded,mean,sd,ci_low,ci_high,
///   statistic,df1,df2,p,p_bonferroni,partial_eta2,generalized_eta2,excluded_trials
/// and per score one `summary` row per variant (mean, sd, CI of the variant), one `anova` row
/// (statistic = F) and one `paired_t` row per pair (mean, sd, CI of the difference a − b;
/// statistic = t, df1 = df). Fields that do not apply are empty; numbers in shortest round-trip
/// form; excluded_trials separated by ';'.
std::string statisticsToCsv(const std::vector<ScoreStatistics>& stats);

/// A short text summary for the terminal: per score F(df1, df2), p, η² and the significant pairs.
std::string statisticsToText(const std::vector<ScoreStatistics>& stats, double alpha = 0.05);

}  // namespace myoknee::study
