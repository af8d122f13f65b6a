#include "myoknee/report/svg_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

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
                     w, h, kFont, escapeXml(title));
}

std::string text(double x, double y, const std::string& s, const std::string& extra = "") {
  return fmt::format("<text x=\"{}\" y=\"{}\" {}>{}</text>\n", px(x), px(y), extra, escapeXml(s));
}

/// Grid, ticks and tick labels of both axes, the frame and the axis labels.
std::string axes(const Axis& x, const Axis* xAxis, const Axis& y, const std::string& xLabel, const std::string& yLabel, double plotTop,
                 double plotBottom, double plotLeft, double plotRight, double height) {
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
  if (!xLabel.empty()) s += text((plotLeft + plotRight) / 2, height - 10, xLabel, "text-anchor=\"middle\" font-size=\"14\" fill=\"#111\"");
  const double cy = (plotTop + plotBottom) / 2;
  s += fmt::format("<text x=\"16\" y=\"{0}\" transform=\"rotate(-90 16 {0})\" text-anchor=\"middle\" font-size=\"14\" fill=\"#111\">{1}</text>\n",
                   px(cy), escapeXml(yLabel));
  return s;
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
  const double legendWidth = 212;
  const double left = 66, right = plot.width - legendWidth - 10, top = 34, bottom = plot.height - 46;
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
  const Axis x = makeAxis(xr, plot.xFromZero, left, right, 5);
  const Axis y = makeAxis(yr, plot.yFromZero, bottom, top, 5);
  std::string s = svgOpen(plot.width, plot.height, plot.title);
  s += text(left, 21, plot.title, "font-size=\"15\" font-weight=\"600\" fill=\"#111\"");
  s += axes(x, &x, y, plot.xLabel, plot.yLabel, top, bottom, left, right, plot.height);
  // Bands first (under every line), then lines, then markers.
  for (const PlotSeries& ps : plot.series) {
    if (ps.lower.size() != ps.x.size() || ps.upper.size() != ps.x.size() || ps.markersOnly) continue;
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
  // Legend.
  double ly = top + 8;
  const double lx = right + 14;
  for (const PlotSeries& ps : plot.series) {
    if (!ps.inLegend) continue;
    if (ps.markersOnly)
      s += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{}\"/>\n", px(lx + 11), px(ly), ps.colour);
    else {
      if (ps.lower.size() == ps.x.size() && !ps.x.empty())
        s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"22\" height=\"10\" fill=\"{}\" fill-opacity=\"0.16\"/>\n", px(lx), px(ly - 5), ps.colour);
      s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n", px(lx), px(ly), px(lx + 22), px(ly),
                       ps.colour, ps.strokeWidth, ps.dashed ? " stroke-dasharray=\"6 4\"" : "");
    }
    s += text(lx + 28, ly + 4.5, ps.label, "font-size=\"12\" fill=\"#222\"");
    ly += 19;
  }
  for (const std::string& n : plot.notes) {
    s += text(lx, ly + 4.5, n, "font-size=\"12\" fill=\"#555\"");
    ly += 17;
  }
  s += "</svg>\n";
  return s;
}

std::string renderBarChart(const BarChart& chart) {
  const double left = 62, right = chart.width - 12, top = 34;
  std::vector<std::string> caption;
  for (size_t at = 0; at < chart.caption.size();) {
    const size_t nl = std::min(chart.caption.find('\n', at), chart.caption.size());
    caption.push_back(chart.caption.substr(at, nl - at));
    at = nl + 1;
  }
  const double bottom = chart.height - 66 - 16 * static_cast<double>(caption.size());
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
  std::string s = svgOpen(chart.width, chart.height, chart.title);
  s += text(left, 21, chart.title, "font-size=\"15\" font-weight=\"600\" fill=\"#111\"");
  Axis none;
  s += axes(none, nullptr, y, "", chart.yLabel, top, bottom, left, right, chart.height);
  const size_t n = chart.bars.size();
  const double slot = (right - left) / std::max<size_t>(1, n), barWidth = slot * 0.62;
  const double zero = y.map(0);
  std::vector<double> centre(n);
  for (size_t i = 0; i < n; ++i) {
    const Bar& b = chart.bars[i];
    centre[i] = left + slot * (static_cast<double>(i) + 0.5);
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
    s += fmt::format("<text x=\"{0}\" y=\"{1}\" transform=\"rotate(-25 {0} {1})\" text-anchor=\"end\" font-size=\"12\" fill=\"#222\">{2}</text>\n",
                     px(centre[i] + 4), px(bottom + 16), escapeXml(b.label));
  }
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
  for (size_t i = 0; i < caption.size(); ++i)
    s += text(12, chart.height - 8 - 16 * static_cast<double>(caption.size() - 1 - i), caption[i], "font-size=\"12\" fill=\"#444\"");
  s += "</svg>\n";
  return s;
}

}  // namespace myoknee::report
