// The study report: one self-contained HTML file (inline CSS, figures as inline SVG from
// report/svg_plot.h, no script, no external resource), readable offline in any browser.
//
// Sections: the study at a glance (subjects, trials, variants, runs, dropped cells); contact force
// against in vivo, excitations against EMG and moments against inverse dynamics, each item as the
// mean ± SD over trials per variant with the reference's mean ± SD, on a common percent-of-window
// axis (every series resampled linearly onto `percentPoints` points over its own first…last
// sample, as study::alignInPercent does); bars of RMSE (rmse_bw when the table has it) and R² per
// score with the 95 % CI of the mean over the complete-case trials and brackets marking the pairs
// whose Bonferroni-corrected paired t-test has p < alpha (* < 0.05, ** < 0.01, *** < 0.001), the
// ANOVA under each chart; the per-frame convergence of every run (iterations against percent of
// the run's frames, frames with status ≠ 0 marked) with a table of counts; the ANOVA and post-hoc
// tables (study/statistics.h); the settings and version files of the study, each run's header
// comments (the settings its files were written with) and the versions of myoknee and its libraries.
#pragma once

#include "myoknee/report/study_folder.h"

#include <string>
#include <vector>

namespace myoknee::report {

struct ReportSettings {
  std::string title = "myoknee study report";
  std::vector<std::pair<std::string, std::string>> versions;  ///< e.g. {"myoknee", "0.1.0"}; the libraries' are added
  int percentPoints = 101;
  double alpha = 0.05;
};

struct Report {
  std::string html;
  int figures = 0;                    ///< <svg> elements
  int curves = 0;                     ///< mean curves drawn (one polyline each, percentPoints points)
  int convergenceLines = 0;           ///< one polyline per run, one point per frame
  std::vector<std::string> notes;     ///< what was left out and why (also in the report)
};

/// Reads the study's files and writes the report. Throws InputError (file, line or column, what
/// was expected) for a bad score table, a series file that cannot be read, a convergence file
/// without status and iterations columns.
Report buildReport(const StudyFiles& files, const ReportSettings& settings);

}  // namespace myoknee::report
