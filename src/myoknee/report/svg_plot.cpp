#include "myoknee/report/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string_view>

namespace myoknee::report {

namespace {

constexpr const char* kFont = "font-family=\"system-ui, -apple-system, 'Segoe UI', 'DejaVu Sans', sans-serif\"";

/// Coordinates in SVG with two decimals (enough at screen scale, keeps the file small).
std::string px(double v) { return fmt::format("{:.2f}", v); }

int decimalsFor(double step) { return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))); }

std::string tickText(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0;
  return fmt::format("{:.{}f}", v, decimalsFor(step));
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

/// An axis mapping data [ticks.front(), ticks.back()] onto pixels [p0, p1].
struct Axis {
  std::vector<double> ticks;
  double p0 = 0, p1 = 1;
  double lo() const { return ticks.front(); }
  double hi() const { return ticks.back(); }
  double map(double v) const { return p0 + (v - lo()) / (hi() - lo()) * (p1 - p0); }
  double step() const { return ticks.size() > 1 ? ticks[1] - ticks[0] : 1; }
};

Axis makeAxis(Range r, bool fromZero, double p0, double p1, int target) {
  if (r.empty()) r = {0, 1};
  if (fromZero) r.add(0);
  if (r.hi - r.lo < 1e-12 * std::max(1.0, std::abs(r.hi))) {
    const double d = std::max(std::abs(r.hi) * 0.1, 1e-3);
    r.lo -= d;
    r.hi += d;
  }
  Axis a;
  a.ticks = niceTicks(r.lo, r.hi, target);
  a.p0 = p0;
  a.p1 = p1;
  return a;
}

std::string svgOpen(double w, double h, const std::string& title) {
  return fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" role=\"img\" "
                     "{2} font-size=\"13\"><title>{3}</title>\n"
                     "<rect x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" fill=\"#ffffff\"/>\n",
                     px(w), px(h), kFont, escapeXml(title));
}

std::string text(double x, double y, const std::string& s, const std::string& extra = "") {
  return fmt::format("<text x=\"{}\" y=\"{}\" {}>{}</text>\n", px(x), px(y), extra, escapeXml(s));
}

/// Text lines, each at its own baseline `lineHeight` below the previous one.
std::string lines(double x, double y, const std::vector<std::string>& ls, double lineHeight, const std::string& extra) {
  std::string s;
  for (size_t i = 0; i < ls.size(); ++i) s += text(x, y + lineHeight * static_cast<double>(i), ls[i], extra);
  return s;
}

/// The width a string takes, estimated from the advance widths of DejaVu Sans (the widest of the
/// report's fonts), rounded up per class of character, at `font` px; `bold` adds 8 %.
double textWidth(const std::string& s, double font, bool bold = false) {
  double em = 0;
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const size_t len = c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
    if (len > 1) em += 0.70;  // ², ·, −, ±, η, …
    else if (std::string_view("iljtfr.,:;|!()[]' ").find(static_cast<char>(c)) != std::string_view::npos) em += 0.42;
    else if (c == 'm' || c == 'w' || c == 'M' || c == 'W' || c == '%') em += 1.0;
    else if (std::isupper(c)) em += 0.78;
    else em += 0.66;
    i += len;
  }
  return em * font * (bold ? 1.08 : 1.0);
}

/// `s` broken into lines no wider than `width` (textWidth), at spaces, after '_', '/', '·'
/// and ',' where possible, else inside a word.
std::vector<std::string> wrapText(const std::string& s, double width, double font, bool bold = false) {
  std::vector<std::string> tokens;  // each ends at a break opportunity
  std::string cur;
  for (size_t i = 0; i < s.size(); ++i) {
    cur += s[i];
    const bool breakAfter = s[i] == ' ' || s[i] == '_' || s[i] == '/' || s[i] == ',' ||
                            (i >= 1 && s.compare(i - 1, 2, "\xC2\xB7") == 0);
    if (breakAfter) tokens.push_back(cur), cur.clear();
  }
  if (!cur.empty()) tokens.push_back(cur);
  std::vector<std::string> out;
  std::string line;
  for (std::string t : tokens) {
    if (!line.empty() && textWidth(line + t, font, bold) > width) {
      while (!line.empty() && line.back() == ' ') line.pop_back();
      out.push_back(line), line.clear();
    }
    while (textWidth(t, font, bold) > width && t.size() > 1) {  // a word longer than the line
      size_t cut = 1;
      while (cut < t.size() && textWidth(t.substr(0, cut + 1), font, bold) <= width) ++cut;
      while (cut < t.size() && (static_cast<unsigned char>(t[cut]) & 0xC0) == 0x80) ++cut;  // not inside a UTF-8 character
      out.push_back(t.substr(0, cut));
      t = t.substr(cut);
    }
    line += t;
  }
  while (!line.empty() && line.back() == ' ') line.pop_back();
  if (!line.empty() || out.empty()) out.push_back(line);
  return out;
}

/// The widest tick label of an axis [px].
double tickLabelWidth(const Axis& a, double font) {
  double w = 0;
  for (double t : a.ticks) w = std::max(w, textWidth(tickText(t, a.step()), font));
  return w;
}

/// Grid, ticks and tick labels of both axes, the frame and the axis labels (the y label rotated at
/// x = 18, its font made smaller when it is longer than the plot is high).
std::string axes(const Axis& x, const Axis* xAxis, const Axis& y, const std::string& xLabel, const std::string& yLabel, double plotTop,
                 double plotBottom, double plotLeft, double plotRight) {
  std::string s;
  for (double t : y.ticks) {
    const double py = y.map(t);
    s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#e3e3e3\" stroke-width=\"1\"/>\n", px(plotLeft), px(py),
                     px(plotRight), px(py));
    s += text(plotLeft - 7, py + 4.5, tickText(t, y.step()), "text-anchor=\"end\" fill=\"#333\"");
  }
  if (xAxis)
    for (double t : x.ticks) {
      const double pxv = x.map(t);
      s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#eeeeee\" stroke-width=\"1\"/>\n", px(pxv), px(plotTop),
                       px(pxv), px(plotBottom));
      s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"#333\" stroke-width=\"1\"/>\n", px(pxv), px(plotBottom),
                       px(plotBottom + 5));
      s += text(pxv, plotBottom + 19, tickText(t, x.step()), "text-anchor=\"middle\" fill=\"#333\"");
    }
  s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#555\" stroke-width=\"1\"/>\n", px(plotLeft),
                   px(plotTop), px(plotRight - plotLeft), px(plotBottom - plotTop));
  if (!xLabel.empty()) s += text((plotLeft + plotRight) / 2, plotBottom + 38, xLabel, "text-anchor=\"middle\" font-size=\"14\" fill=\"#111\"");
  const double cy = (plotTop + plotBottom) / 2;
  const double font = std::max(9.0, std::min(14.0, 14.0 * (plotBottom - plotTop - 4) / std::max(1.0, textWidth(yLabel, 14))));
  s += fmt::format("<text x=\"18\" y=\"{0}\" transform=\"rotate(-90 18 {0})\" text-anchor=\"middle\" font-size=\"{2}\" fill=\"#111\">{1}</text>\n",
                   px(cy), escapeXml(yLabel), px(font));
  return s;
}

/// The left edge of the plot area: room for the rotated y label and the widest tick label.
double plotLeftFor(const Axis& y) { return std::max(56.0, 30 + tickLabelWidth(y, 13) + 10); }

/// A legend entry: a swatch (drawn by `swatch` at its left, 22 px wide) and its label, wrapped.
struct LegendEntry {
  std::string swatch;  ///< SVG with {x} and {y} to be placed (the swatch's left and centre line)
  std::vector<std::string> label;
  double width = 0;
};

/// Legend entries flowed left to right under a figure, in rows across [x0, x1] from y0; a label
/// wider than the row is wrapped. Returns the SVG; `height` gets the height used.
std::string flowLegend(std::vector<LegendEntry> entries, double x0, double x1, double y0, double& height) {
  constexpr double font = 12, line = 15, swatchWidth = 28, gap = 18;
  std::string s;
  double x = x0, y = y0, rowLines = 1;
  for (LegendEntry& e : entries) {
    const double textMax = x1 - x0 - (e.swatch.empty() ? 0 : swatchWidth);
    std::vector<std::string> wrapped;
    for (const std::string& l : e.label)
      for (const std::string& w : wrapText(l, textMax, font)) wrapped.push_back(w);
    double w = 0;
    for (const std::string& l : wrapped) w = std::max(w, textWidth(l, font));
    w += e.swatch.empty() ? 0 : swatchWidth;
    if (x > x0 && x + w > x1) x = x0, y += rowLines * line + 5, rowLines = 1;
    if (!e.swatch.empty()) {
      std::string sw = e.swatch;
      for (const auto& [key, v] : {std::pair{std::string("{x}"), x}, std::pair{std::string("{y}"), y - 4}, std::pair{std::string("{x22}"), x + 22},
                                   std::pair{std::string("{x11}"), x + 11}, std::pair{std::string("{y5}"), y - 9}})
        for (size_t at = sw.find(key); at != std::string::npos; at = sw.find(key)) sw.replace(at, key.size(), px(v));
      s += sw;
    }
    s += lines(x + (e.swatch.empty() ? 0 : swatchWidth), y, wrapped, line, fmt::format("font-size=\"{}\" fill=\"#222\"", font));
    rowLines = std::max(rowLines, static_cast<double>(wrapped.size()));
    x += w + gap;
  }
  height = entries.empty() ? 0 : y - y0 + rowLines * line;
  return s;
}

/// The bars' names: rotated 30° under each bar when every name fits (inside the figure on the
/// left, clear of its neighbour, at most 70 px deep), else numbers under the bars and a key of
/// the names below them (wrapped). `below` gets the first free line under them.
std::string barNames(const BarChart& chart, const std::vector<double>& centre, double slot, double bottom, double& below) {
  const size_t n = chart.bars.size();
  constexpr double font = 12, angle = 30 * M_PI / 180;
  double longest = 0;
  bool rotated = slot * std::sin(angle) >= font + 3;
  for (size_t i = 0; i < n; ++i) {
    const double w = textWidth(chart.bars[i].label, font);
    longest = std::max(longest, w);
    rotated = rotated && centre[i] + 4 - w * std::cos(angle) - font * std::sin(angle) >= 4;
  }
  rotated = rotated && longest * std::sin(angle) <= 70;
  std::string labels;
  below = bottom + 8;
  if (rotated) {
    for (size_t i = 0; i < n; ++i)
      labels += fmt::format("<text x=\"{0}\" y=\"{1}\" transform=\"rotate(-30 {0} {1})\" text-anchor=\"end\" font-size=\"12\" fill=\"#222\">{2}</text>\n",
                            px(centre[i] + 4), px(bottom + 18), escapeXml(chart.bars[i].label));
    below = bottom + 18 + longest * std::sin(angle) + font * std::cos(angle) + 8;
  } else if (n > 0) {
    std::vector<LegendEntry> key;
    for (size_t i = 0; i < n; ++i) {
      labels += text(centre[i], bottom + 17, std::to_string(i + 1), "text-anchor=\"middle\" font-size=\"12\" fill=\"#222\"");
      key.push_back({fmt::format("<rect x=\"{{x}}\" y=\"{{y5}}\" width=\"10\" height=\"10\" fill=\"{}\" fill-opacity=\"0.85\"/>\n",
                                 chart.bars[i].colour),
                     {fmt::format("{} {}", i + 1, chart.bars[i].label)}, 0});
    }
    double keyHeight = 0;
    labels += flowLegend(key, 12, chart.width - 12, bottom + 40, keyHeight);
    below = bottom + 40 + keyHeight - 6;
  }
  return labels;
}

}  // namespace

std::string paletteColour(int index) {
  static const char* colours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#8C6D1F", "#7F7F7F"};
  if (index < 0) return "#000000";
  return colours[index % 8];
}

std::string escapeXml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  return out;
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double step = (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
  const double first = std::floor(lo / step + 1e-9) * step, last = std::ceil(hi / step - 1e-9) * step;
  std::vector<double> t;
  for (int i = 0; first + i * step <= last + step * 1e-9; ++i) t.push_back(first + i * step);
  if (t.size() < 2) t.push_back(first + step);
  return t;
}

std::string renderLinePlot(const LinePlot& plot) {
  Range xr, yr;
  for (const PlotSeries& s : plot.series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      xr.add(s.x[i]);
      yr.add(s.y[i]);
      if (s.lower.size() == s.x.size() && s.upper.size() == s.x.size()) {
        yr.add(s.lower[i]);
        yr.add(s.upper[i]);
      }
    }
  // The title (wrapped), the plot, the x axis and its label, then the legend under it.
  const std::vector<std::string> title = wrapText(plot.title, plot.width - 24, 15, true);
  const double top = 30 + 19 * static_cast<double>(title.size() - 1) + 6, bottom = top + std::max(80.0, plot.height - 90);
  Axis y = makeAxis(yr, plot.yFromZero, bottom, top, 5);
  const double left = plotLeftFor(y), right = plot.width - 16;
  const Axis x = makeAxis(xr, plot.xFromZero, left, right, 5);
  std::vector<LegendEntry> legend;
  for (const PlotSeries& ps : plot.series) {
    if (!ps.inLegend) continue;
    LegendEntry e;
    e.label = {ps.label};
    if (ps.markersOnly) e.swatch = fmt::format("<circle cx=\"{{x11}}\" cy=\"{{y}}\" r=\"4\" fill=\"{}\"/>\n", ps.colour);
    else {
      if (ps.lower.size() == ps.x.size() && !ps.x.empty())
        e.swatch = fmt::format("<rect x=\"{{x}}\" y=\"{{y5}}\" width=\"22\" height=\"10\" fill=\"{}\" fill-opacity=\"0.16\"/>\n", ps.colour);
      e.swatch += fmt::format("<line x1=\"{{x}}\" y1=\"{{y}}\" x2=\"{{x22}}\" y2=\"{{y}}\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n", ps.colour,
                              ps.strokeWidth, ps.dashed ? " stroke-dasharray=\"6 4\"" : "");
    }
    legend.push_back(e);
  }
  for (const std::string& n : plot.notes) legend.push_back({"", {n}, 0});
  double legendHeight = 0;
  const std::string legendSvg = flowLegend(legend, 14, plot.width - 14, bottom + 62, legendHeight);
  const double height = bottom + 48 + (legend.empty() ? 0 : legendHeight + 14) + 4;
  std::string s = svgOpen(plot.width, height, plot.title);
  s += lines(14, 21, title, 19, "font-size=\"15\" font-weight=\"600\" fill=\"#111\"");
  s += axes(x, &x, y, plot.xLabel, plot.yLabel, top, bottom, left, right);
  // Bands first (under every line), then lines, then markers.
  for (const PlotSeries& ps : plot.series) {
    if (ps.lower.size() != ps.x.size() || ps.upper.size() != ps.x.size() || ps.markersOnly || ps.x.empty()) continue;
    std::string pts;
    for (size_t i = 0; i < ps.x.size(); ++i)
      if (std::isfinite(ps.upper[i])) pts += px(x.map(ps.x[i])) + "," + px(y.map(ps.upper[i])) + " ";
    for (size_t i = ps.x.size(); i-- > 0;)
      if (std::isfinite(ps.lower[i])) pts += px(x.map(ps.x[i])) + "," + px(y.map(ps.lower[i])) + " ";
    s += fmt::format("<polygon data-band=\"{}\" points=\"{}\" fill=\"{}\" fill-opacity=\"0.16\" stroke=\"none\"/>\n", escapeXml(ps.label), pts,
                     ps.colour);
  }
  for (const PlotSeries& ps : plot.series) {
    if (ps.markersOnly) continue;
    std::string pts;
    for (size_t i = 0; i < ps.x.size(); ++i)
      if (std::isfinite(ps.x[i]) && std::isfinite(ps.y[i])) pts += px(x.map(ps.x[i])) + "," + px(y.map(ps.y[i])) + " ";
    if (!pts.empty()) pts.pop_back();
    s += fmt::format("<polyline data-label=\"{}\" points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"{}/>\n",
                     escapeXml(ps.label), pts, ps.colour, ps.strokeWidth, ps.dashed ? " stroke-dasharray=\"6 4\"" : "");
  }
  for (const PlotSeries& ps : plot.series) {
    if (!ps.markersOnly) continue;
    s += fmt::format("<g data-label=\"{}\" fill=\"{}\" stroke=\"#ffffff\" stroke-width=\"0.8\">", escapeXml(ps.label), ps.colour);
    for (size_t i = 0; i < ps.x.size(); ++i)
      if (std::isfinite(ps.y[i])) s += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\"/>", px(x.map(ps.x[i])), px(y.map(ps.y[i])));
    s += "</g>\n";
  }
  s += legendSvg;
  s += "</svg>\n";
  return s;
}

std::string renderBarChart(const BarChart& chart) {
  const double width = chart.width;
  const std::vector<std::string> title = wrapText(chart.title, width - 24, 15, true);
  const double top = 30 + 19 * static_cast<double>(title.size() - 1) + 6, bottom = top + std::max(80.0, chart.height - 120);
  Range yr;
  yr.add(0);
  for (const Bar& b : chart.bars) {
    yr.add(b.value);
    yr.add(b.ciLow);
    yr.add(b.ciHigh);
  }
  if (yr.empty()) yr = {0, 1};
  // Room above the bars for the brackets: each level takes 9 % of the data range.
  const double span = std::max(yr.hi - yr.lo, 1e-9);
  const double level = 0.09 * span;
  Range full = yr;
  if (!chart.brackets.empty()) full.add(yr.hi + level * (static_cast<double>(chart.brackets.size()) + 0.6));
  const Axis y = makeAxis(full, true, bottom, top, 5);
  const double left = plotLeftFor(y), right = width - 12;
  const size_t n = chart.bars.size();
  const double slot = (right - left) / static_cast<double>(std::max<size_t>(1, n)), barWidth = slot * 0.62;
  std::vector<double> centre(n);
  for (size_t i = 0; i < n; ++i) centre[i] = left + slot * (static_cast<double>(i) + 0.5);
  double below = 0;  // the first free line under the bars' names
  const std::string labels = barNames(chart, centre, slot, bottom, below);
  std::vector<std::string> caption;
  for (size_t at = 0; at < chart.caption.size();) {
    const size_t nl = std::min(chart.caption.find('\n', at), chart.caption.size());
    for (const std::string& l : wrapText(chart.caption.substr(at, nl - at), width - 24, 12)) caption.push_back(l);
    at = nl + 1;
  }
  const double height = below + 16 * static_cast<double>(caption.size()) + 10;
  std::string s = svgOpen(width, height, chart.title);
  s += lines(12, 21, title, 19, "font-size=\"15\" font-weight=\"600\" fill=\"#111\"");
  Axis none;
  s += axes(none, nullptr, y, "", chart.yLabel, top, bottom, left, right);
  const double zero = y.map(0);
  for (size_t i = 0; i < n; ++i) {
    const Bar& b = chart.bars[i];
    if (std::isfinite(b.value)) {
      const double yv = y.map(b.value);
      s += fmt::format("<rect data-label=\"{}\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"0.85\"/>\n",
                       escapeXml(b.label), px(centre[i] - barWidth / 2), px(std::min(yv, zero)), px(barWidth), px(std::abs(zero - yv)),
                       b.colour);
    }
    if (std::isfinite(b.ciLow) && std::isfinite(b.ciHigh)) {
      const double y0 = y.map(b.ciLow), y1 = y.map(b.ciHigh), c = centre[i], w = barWidth * 0.22;
      s += fmt::format("<path d=\"M{0},{1}V{2}M{3},{1}H{4}M{3},{2}H{4}\" stroke=\"#222\" stroke-width=\"1.5\" fill=\"none\"/>\n", px(c),
                       px(y0), px(y1), px(c - w), px(c + w));
    }
  }
  s += labels;
  s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#555\" stroke-width=\"1\"/>\n", px(left), px(zero), px(right),
                   px(zero));
  // Brackets, shortest first, each on its own level above every bar's whisker.
  std::vector<Bracket> order = chart.brackets;
  std::stable_sort(order.begin(), order.end(), [](const Bracket& p, const Bracket& q) { return std::abs(p.b - p.a) < std::abs(q.b - q.a); });
  for (size_t k = 0; k < order.size(); ++k) {
    const Bracket& br = order[k];
    const double yl = y.map(yr.hi + level * (static_cast<double>(k) + 0.5));
    const double xa = centre[static_cast<size_t>(br.a)], xb = centre[static_cast<size_t>(br.b)];
    s += fmt::format("<path data-bracket=\"{}-{}\" d=\"M{},{}V{}H{}V{}\" stroke=\"#222\" stroke-width=\"1.2\" fill=\"none\"/>\n", br.a, br.b,
                     px(xa), px(yl + 5), px(yl), px(xb), px(yl + 5));
    s += text((xa + xb) / 2, yl - 2, br.mark, "text-anchor=\"middle\" font-size=\"14\" font-weight=\"700\" fill=\"#222\"");
  }
  s += lines(12, below + 12, caption, 16, "font-size=\"12\" fill=\"#444\"");
  s += "</svg>\n";
  return s;
}

}  // namespace myoknee::report
