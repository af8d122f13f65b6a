#include "myoknee/io/trc.h"

#include "myoknee/error.h"
#include "myoknee/version.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/text_scan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <unordered_set>

namespace myoknee::io {

namespace {

using text::lineRef;
using text::inQuotes;

// Splits a line into fields: on tabs when it has any (empty fields mark missing markers),
// otherwise on runs of blanks. Fields are trimmed. `fields` is reused between lines.
void splitFields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  if (line.find('\t') != std::string_view::npos) {
    std::size_t start = 0;
    while (start <= line.size()) {
      std::size_t end = line.find('\t', start);
      if (end == std::string_view::npos) end = line.size();
      fields.push_back(text::trim(line.substr(start, end - start)));
      start = end + 1;
    }
    return;
  }
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && text::isSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !text::isSpace(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
}

// Metres per unit of the file, or 0 for a unit we do not know.
double metresPer(std::string_view units) {
  if (units == "mm" || units == "MM") return 1e-3;
  if (units == "cm" || units == "CM") return 1e-2;
  if (units == "m" || units == "M") return 1.0;
  return 0.0;
}

}  // namespace

namespace {
// Largest plausible |marker coordinate| in metres (a capture volume is metres across).
constexpr double kMaxMarkerDistance = 100.0;
}  // namespace

MarkerTable readTrc(const std::string& path) {
  const std::string content = text::readFile(path);
  text::LineReader lines(content);
  MarkerTable table;
  table.source = path;
  std::string_view line;
  std::vector<std::string_view> fields;
  auto nextHeaderLine = [&](const char* what) {
    if (!lines.next(line))
      throw InputError(inputMessage(path, lineRef(lines.lineNumber() + 1), std::string("end of file; expected ") + what));
  };

  // Line 1: "PathFileType 4 (X/Y/Z) <original path>".
  nextHeaderLine("the 'PathFileType' line");
  if (text::trim(line).substr(0, 12) != "PathFileType")
    throw InputError(inputMessage(path, lineRef(1), "expected a TRC file starting with 'PathFileType', found " + inQuotes(text::trim(line))));

  // Lines 2 and 3: header keys and their values, matched by position.
  nextHeaderLine("the line of header keys (DataRate, NumFrames, NumMarkers, Units, ...)");
  splitFields(line, fields);
  const std::vector<std::string_view> keys = fields;
  nextHeaderLine("the line of header values");
  splitFields(line, fields);
  const std::vector<std::string_view> values = fields;
  auto value = [&](std::string_view key) -> std::string_view {
    for (std::size_t k = 0; k < keys.size(); ++k)
      if (keys[k] == key) {
        if (k < values.size() && !values[k].empty()) return values[k];
        throw InputError(inputMessage(path, lineRef(3), "no value for header key " + inQuotes(key)));
      }
    throw InputError(inputMessage(path, lineRef(2), "missing header key " + inQuotes(key)));
  };
  if (text::parseDouble(value("DataRate"), table.dataRate) != text::NumberStatus::ok || !(table.dataRate > 0) ||
      !std::isfinite(table.dataRate))
    throw InputError(inputMessage(path, lineRef(3), "expected a positive DataRate, found " + inQuotes(value("DataRate"))));
  long numFrames = 0, numMarkers = 0;
  if (!text::parseCount(value("NumFrames"), numFrames))
    throw InputError(inputMessage(path, lineRef(3), "expected an integer NumFrames, found " + inQuotes(value("NumFrames"))));
  if (!text::parseCount(value("NumMarkers"), numMarkers))
    throw InputError(inputMessage(path, lineRef(3), "expected an integer NumMarkers, found " + inQuotes(value("NumMarkers"))));
  table.units = value("Units");
  for (std::size_t k = 0; k < keys.size() && k < values.size(); ++k) {
    long start = 0;
    if (keys[k] == "OrigDataStartFrame" && text::parseCount(values[k], start)) table.origDataStartFrame = static_cast<int>(start);
  }
  const double scale = metresPer(table.units);
  if (scale == 0.0)
    throw InputError(inputMessage(path, lineRef(3), "unknown Units " + inQuotes(table.units) + " (expected mm, cm or m)"));

  // Line 4: "Frame#  Time  M1 _ _  M2 ...": every non-empty field after Time names a marker.
  nextHeaderLine("the 'Frame#  Time  marker names' line");
  splitFields(line, fields);
  if (fields.size() < 2 || fields[0] != "Frame#")
    throw InputError(inputMessage(path, lineRef(4), "expected the marker names line starting with 'Frame#', found " +
                                                        inQuotes(text::trim(line))));
  std::unordered_set<std::string_view> seen;
  for (std::size_t k = 2; k < fields.size(); ++k) {
    if (fields[k].empty()) continue;
    if (!seen.insert(fields[k]).second)
      throw InputError(inputMessage(path, lineRef(4), "duplicate marker name " + inQuotes(fields[k])));
    table.markers.emplace_back(fields[k]);
  }
  if (table.markers.size() != static_cast<std::size_t>(numMarkers))
    throw InputError(inputMessage(path, lineRef(4), "the header says NumMarkers=" + std::to_string(numMarkers) +
                                                        " but this line names " + std::to_string(table.markers.size()) +
                                                        " markers"));

  // Line 5: the X1 Y1 Z1 ... coordinate labels; nothing in it is needed.
  nextHeaderLine("the line of coordinate labels (X1 Y1 Z1 ...)");

  // Data rows: frame, time, then x y z per marker; empty or absent fields are gaps (NaN).
  const std::size_t nCoordinates = 3 * table.markers.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> xyz;
  const std::size_t framesHint = text::capacityHint(numFrames, content.size(), 2 * (nCoordinates + 2));  // a full row's fields and tabs
  xyz.reserve(framesHint * nCoordinates);
  table.time.reserve(framesHint);
  while (lines.next(line)) {
    if (text::isBlank(line)) continue;
    const int number = lines.lineNumber();
    splitFields(line, fields);
    if (fields.size() < 2 || fields[0].empty() || fields[1].empty())
      throw InputError(inputMessage(path, lineRef(number), "truncated row: expected the frame number and the time, found " +
                                                               inQuotes(text::trim(line))));
    double frame = 0, time = 0;
    if (text::parseDouble(fields[0], frame) != text::NumberStatus::ok || !std::isfinite(frame))
      throw InputError(inputMessage(path, lineRef(number), "expected a frame number, found " + inQuotes(fields[0])));
    if (text::parseDouble(fields[1], time) != text::NumberStatus::ok || !std::isfinite(time))
      throw InputError(inputMessage(path, lineRef(number), "expected a finite time, found " + inQuotes(fields[1])));
    if (!table.time.empty() && !(time > table.time.back()))
      throw InputError(inputMessage(path, lineRef(number), "time " + std::string(fields[1]) +
                                                               " does not increase (previous frame's time is " +
                                                               std::to_string(table.time.back()) + ")"));
    table.time.push_back(time);

    for (std::size_t k = 0; k < nCoordinates; ++k) {
      const std::size_t f = k + 2;
      double v = nan;
      if (f < fields.size() && !fields[f].empty()) {
        if (text::parseDouble(fields[f], v) != text::NumberStatus::ok || std::isinf(v))
          throw InputError(inputMessage(path, lineRef(number), "marker " + inQuotes(table.markers[k / 3]) + " " +
                                                                   "XYZ"[k % 3] + ": expected a number, found " +
                                                                   inQuotes(fields[f])));
        v *= scale;
      }
      xyz.push_back(v);
    }
    for (std::size_t f = nCoordinates + 2; f < fields.size(); ++f)
      if (!fields[f].empty())
        throw InputError(inputMessage(path, lineRef(number), "more values than the " + std::to_string(table.markers.size()) +
                                                                 " markers need (field " + std::to_string(f + 1) + " is " +
                                                                 inQuotes(fields[f]) + ")"));

    // A marker with any coordinate missing is missing as a whole.
    double* row = xyz.data() + xyz.size() - nCoordinates;
    for (std::size_t m = 0; m < table.markers.size(); ++m)
      if (std::isnan(row[3 * m]) || std::isnan(row[3 * m + 1]) || std::isnan(row[3 * m + 2]))
        row[3 * m] = row[3 * m + 1] = row[3 * m + 2] = nan;
  }
  if (table.time.size() != static_cast<std::size_t>(numFrames))
    throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "the header says NumFrames=" + std::to_string(numFrames) +
                                                                         " but the file has " +
                                                                         std::to_string(table.time.size()) + " data rows"));

  if (table.time.empty())
    throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected marker frames after the header, found none"));
  // Plausibility: a gait lab is metres across. Positions beyond kMaxMarkerDistance (after the unit
  // conversion) are almost always millimetres declared as metres; the file is refused, not used.
  double largest = 0;
  for (double v : xyz)
    if (!std::isnan(v)) largest = std::max(largest, std::abs(v));
  if (largest > kMaxMarkerDistance)
    throw InputError(inputMessage(path, lineRef(3), fmt::format("a marker coordinate of {:.4g} m (Units {}): positions beyond {} m are "
                                                                "not plausible; are the Units right (mm written as m)?",
                                                                largest, table.units, kMaxMarkerDistance)));
  table.xyz = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      xyz.data(), static_cast<Eigen::Index>(table.time.size()), static_cast<Eigen::Index>(nCoordinates));
  return table;
}

}  // namespace myoknee::io

namespace myoknee::io {

void writeTrc(const MarkerTable& m, const std::string& path, const std::string& units) {
  const double scale = units == "mm" ? 1000.0 : units == "m" ? 1.0 : 0.0;
  if (scale == 0.0) throw InputError(inputMessage(finalName(path), "", "TRC units must be mm or m, not '" + units + "'"));
  const Eigen::Index n = static_cast<Eigen::Index>(m.time.size());
  const int nm = static_cast<int>(m.markers.size());
  if (m.xyz.rows() != n || m.xyz.cols() != 3 * nm)
    throw InputError(inputMessage(finalName(path), "", "marker table sizes disagree (time, markers, xyz)"));
  const double rate = m.dataRate > 0 ? m.dataRate : (n > 1 ? (n - 1) / (m.time.back() - m.time.front()) : 0.0);

  std::string out;
  // OpenSim's TRCFileAdapter keeps line 1 whole as the "header" metadata, so the writer's name
  // after the file name is read as it is written.
  out += "PathFileType\t4\t(X/Y/Z)\t" + std::filesystem::path(path).filename().string() + "\t" + writtenBy() + "\n";
  out += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  out += fmt::format("{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n", rate, rate, n, nm, units, rate, m.origDataStartFrame, n);
  out += "Frame#\tTime";
  for (const auto& name : m.markers) out += "\t" + name + "\t\t";
  out += "\n\t";
  for (int k = 0; k < nm; ++k) out += fmt::format("\tX{0}\tY{0}\tZ{0}", k + 1);
  out += "\n\n";
  for (Eigen::Index r = 0; r < n; ++r) {
    out += std::to_string(r + 1) + "\t";
    text::appendNumber(out, m.time[r]);
    // A missing marker is written NaN, never an empty field: OpenSim's TRCFileAdapter drops
    // trailing empty fields and then refuses the row's column count.
    for (int k = 0; k < 3 * nm; ++k) {
      out += "\t";
      text::appendNumber(out, m.xyz(r, k) * scale);
    }
    out += "\n";
  }
  AtomicFile f(path);
  f.stream() << out;
  f.commit();
}

std::vector<std::pair<std::string, int>> zeroSamples(const MarkerTable& t) {
  std::vector<std::pair<std::string, int>> out;
  for (size_t m = 0; m < t.markers.size(); ++m) {
    int n = 0;
    for (Eigen::Index f = 0; f < t.xyz.rows(); ++f) n += t.xyz.block<1, 3>(f, 3 * static_cast<Eigen::Index>(m)).isZero(0.0);
    if (n > 0) out.emplace_back(t.markers[m], n);
  }
  return out;
}

int zeroSamplesToGaps(MarkerTable& t) {
  int n = 0;
  for (Eigen::Index f = 0; f < t.xyz.rows(); ++f)
    for (Eigen::Index m = 0; 3 * m < t.xyz.cols(); ++m)
      if (t.xyz.block<1, 3>(f, 3 * m).isZero(0.0)) {
        t.xyz.block<1, 3>(f, 3 * m).setConstant(std::numeric_limits<double>::quiet_NaN());
        ++n;
      }
  return n;
}

}  // namespace myoknee::io
