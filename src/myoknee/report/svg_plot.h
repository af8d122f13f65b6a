// Figures for the HTML report as inline SVG text, written by the project (no plotting library,
// no script): line plots with ±SD bands and markers, and bar charts with confidence-interval
// whiskers and significance brackets. Axis labels, ticks, a legend and a title on every figure;
// sizes in CSS pixels, fonts 12–15 px. Nothing is cut or drawn over: the legend flows under the
// plot in rows, a name wider than the figure wrapped (titles and captions too); the plot's left
// margin fits its widest tick label; a bar chart's names are rotated under the bars when they fit,
// else the bars are numbered and keyed under the chart, its caption below them. The figure's
// height grows with what it holds (`height` sizes the plot part); text widths are estimated from
// DejaVu Sans's advances, rounded up (Report.TextFitsAndOverlapsNothingInHeadlessChromiumAtTwoWidths
// measures them as drawn).
//
// Every line is one <polyline> whose `points` hold exactly the series' finite (x, y) samples, in
// order, and carry data-label="<series label>", so a reader (or a test) can count the data. A
// band is a <polygon>; markers are <circle>s in a <g data-label=…>.
#pragma once

#include <string>
#include <vector>

namespace myoknee::report {

/// A colour-blind-safe palette (Okabe & Ito 2008), cycled by index; index < 0 is black.
std::string paletteColour(int index);

struct PlotSeries {
  std::string label;
  std::string colour = "#000000";
  std::vector<double> x, y;
  std::vector<double> lower, upper;  ///< a band (e.g. mean ± SD) when both have x.size() values
  double strokeWidth = 2;
  bool dashed = false;
  bool markersOnly = false;  ///< circles at the points instead of a line
  bool inLegend = true;
};

struct LinePlot {
  std::string title, xLabel, yLabel;
  std::vector<PlotSeries> series;
  std::vector<std::string> notes;  ///< extra legend lines (text only)
  double width = 660, height = 340;  ///< height: title, plot and x axis; the legend adds to it
  bool xFromZero = false, yFromZero = false;  ///< include 0 in the axis range
};

struct Bar {
  std::string label, colour;
  double value = 0, ciLow = 0, ciHigh = 0;  ///< NaN CI: no whisker
};

/// A bracket over bars a and b (indices) with a mark such as "*", "**", "***".
struct Bracket {
  int a = 0, b = 0;
  std::string mark;
};

struct BarChart {
  std::string title, yLabel, caption;  ///< caption: lines ('\n') under the chart (e.g. the ANOVA)
  std::vector<Bar> bars;
  std::vector<Bracket> brackets;
  double width = 330, height = 320;  ///< height: title, plot; the bar names, key and caption add to it
};

/// The SVG element of a figure.
std::string renderLinePlot(const LinePlot& plot);
std::string renderBarChart(const BarChart& chart);

/// Text with &, <, >, " and ' escaped for HTML and SVG.
std::string escapeXml(const std::string& s);

/// Tick positions covering [lo, hi]: about `target` round steps (1, 2, 5 × 10^k); the returned
/// ticks start at or below lo and end at or above hi.
std::vector<double> niceTicks(double lo, double hi, int target = 5);

}  // namespace myoknee::report
