#include "myoknee/io/table.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/text_scan.h"
#include "myoknee/version.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <unordered_set>

namespace myoknee::io {

namespace {

using text::lineRef;
using text::inQuotes;

// Header keys that readSto interprets and writeSto writes itself; they are not kept in Table::header.
// myokneeVersion names the writer of the file (src/myoknee/version.h): a file written again names
// the program that wrote it this time.
bool isReservedKey(std::string_view key) {
  return key == "nRows" || key == "nColumns" || key == "inDegrees" || key == "version" || key == "myokneeVersion";
}

// What the header told us beyond what goes into the Table.
struct HeaderCounts {
  long nRows = -1;     // -1: not given
  long nColumns = -1;
};

// Reads header lines up to `endheader`; fills name, header, comments and inDegrees.
HeaderCounts readHeader(text::LineReader& lines, const std::string& path, Table& table) {
  HeaderCounts counts;
  std::string_view line;
  while (lines.next(line)) {
    const std::string_view s = text::trim(line);
    const int number = lines.lineNumber();
    if (s == "endheader") return counts;
    if (s.empty()) continue;
    const std::size_t eq = s.find('=');

    // A first line without '=' is the version=1 name line; later ones are free comments.
    if (eq == std::string_view::npos) {
      if (number == 1)
        table.name = s;
      else
        table.comments.emplace_back(s);
      continue;
    }

    const std::string_view key = text::trim(s.substr(0, eq));
    const std::string_view value = text::trim(s.substr(eq + 1));
    if (key == "nRows" || key == "nColumns") {
      long n = 0;
      if (!text::parseCount(value, n))
        throw InputError(inputMessage(path, lineRef(number),
                                      "expected a non-negative integer after " + std::string(key) + "=, found " + inQuotes(value)));
      (key == "nRows" ? counts.nRows : counts.nColumns) = n;
    } else if (key == "inDegrees") {
      if (value == "yes" || value == "Yes" || value == "YES")
        table.inDegrees = true;
      else if (value == "no" || value == "No" || value == "NO")
        table.inDegrees = false;
      else
        throw InputError(inputMessage(path, lineRef(number), "expected inDegrees=yes or inDegrees=no, found " + inQuotes(value)));
    } else if (!isReservedKey(key)) {
      table.header[std::string(key)] = std::string(value);
    }
  }
  if (lines.lineNumber() == 0) throw InputError(inputMessage(path, "", "the file is empty (expected a .sto/.mot header ending with 'endheader')"));
  throw InputError(inputMessage(path, lineRef(lines.lineNumber()),
                                "end of file before the 'endheader' line that ends the header"));
}

// Splits the label row: on tabs when it has any (labels may hold spaces), else on blanks.
std::vector<std::string> splitLabels(std::string_view row, const std::string& path, int number) {
  std::vector<std::string> labels;
  const bool tabbed = row.find('\t') != std::string_view::npos;
  if (tabbed) {
    std::size_t start = 0;
    while (start <= row.size()) {
      std::size_t end = row.find('\t', start);
      if (end == std::string_view::npos) end = row.size();
      labels.emplace_back(text::trim(row.substr(start, end - start)));
      start = end + 1;
    }
    // Trailing tabs are harmless; an empty label between two others is not.
    while (!labels.empty() && labels.back().empty()) labels.pop_back();
    for (std::size_t k = 0; k < labels.size(); ++k)
      if (labels[k].empty())
        throw InputError(inputMessage(path, lineRef(number), "empty column label in column " + std::to_string(k + 1)));
  } else {
    std::size_t i = 0;
    while (i < row.size()) {
      while (i < row.size() && text::isSpace(row[i])) ++i;
      const std::size_t start = i;
      while (i < row.size() && !text::isSpace(row[i])) ++i;
      if (i > start) labels.emplace_back(row.substr(start, i - start));
    }
  }
  return labels;
}

}  // namespace

Table readSto(const std::string& path, bool allowNaN) {
  const std::string content = text::readFile(path);
  text::LineReader lines(content);
  Table table;
  table.source = path;
  const HeaderCounts counts = readHeader(lines, path, table);
  if (table.name.empty()) table.name = std::filesystem::path(path).stem().string();

  // The label row is the first non-blank line after endheader.
  std::string_view line;
  bool haveLabels = false;
  while (!haveLabels && lines.next(line)) haveLabels = !text::isBlank(line);
  if (!haveLabels)
    throw InputError(inputMessage(path, lineRef(lines.lineNumber()), "expected the row of column labels after 'endheader'"));
  const int labelLine = lines.lineNumber();
  std::vector<std::string> labels = splitLabels(line, path, labelLine);
  if (labels.empty())
    throw InputError(inputMessage(path, lineRef(labelLine), "expected the row of column labels after 'endheader'"));
  if (counts.nColumns >= 0 && static_cast<std::size_t>(counts.nColumns) != labels.size())
    throw InputError(inputMessage(path, lineRef(labelLine),
                                  "the header says nColumns=" + std::to_string(counts.nColumns) + " but the label row has " +
                                      std::to_string(labels.size()) + " labels (time included)"));
  std::unordered_set<std::string> seen;
  for (const auto& label : labels)
    if (!seen.insert(label).second)
      throw InputError(inputMessage(path, lineRef(labelLine), "duplicate column label " + inQuotes(label)));

  // The first column is time, whatever its label.
  table.timeLabel = labels.front();
  table.labels.assign(labels.begin() + 1, labels.end());
  const std::size_t nValues = labels.size();
  const std::size_t nData = nValues - 1;

  // Numbers go row by row into one buffer, mapped into the column-major matrix at the end.
  std::vector<double> values;
  const std::size_t rowsHint = text::capacityHint(counts.nRows, content.size(), 2 * nValues);  // a row: nValues numbers and separators
  values.reserve(rowsHint * nData);
  table.time.reserve(rowsHint);
  while (lines.next(line)) {
    if (text::isBlank(line)) continue;
    const int number = lines.lineNumber();
    std::size_t found = 0;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && text::isSpace(line[i])) ++i;
      if (i == line.size()) break;
      const std::size_t start = i;
      while (i < line.size() && !text::isSpace(line[i])) ++i;
      const std::size_t k = found++;
      if (k >= nValues) continue;  // counted, reported below

      const std::string_view token = line.substr(start, i - start);
      const std::string& label = labels[k];
      double v = 0;
      const text::NumberStatus status = text::parseDouble(token, v);
      if (status != text::NumberStatus::ok)
        throw InputError(inputMessage(path, lineRef(number),
                                      "column " + std::to_string(k + 1) + " (" + inQuotes(label) + "): " +
                                          (status == text::NumberStatus::outOfRange ? "number out of the range of a double: "
                                                                                    : "expected a number, found ") +
                                          inQuotes(token)));
      if (std::isinf(v) || (std::isnan(v) && (k == 0 || !allowNaN)))
        throw InputError(inputMessage(path, lineRef(number),
                                      "column " + std::to_string(k + 1) + " (" + inQuotes(label) + "): expected a finite number, found " +
                                          inQuotes(token) + (k == 0 || std::isinf(v) ? "" : " (NaN is admitted only with allowNaN)")));
      if (k == 0) {
        if (!table.time.empty() && !(v > table.time.back()))
          throw InputError(inputMessage(path, lineRef(number),
                                        "time " + std::string(token) + " does not increase (previous row's time is " +
                                            std::to_string(table.time.back()) + ")"));
        table.time.push_back(v);
      } else {
        values.push_back(v);
      }
    }
    if (found != nValues)
      throw InputError(inputMessage(path, lineRef(number),
                                    "expected " + std::to_string(nValues) + " values (time and " + std::to_string(nData) +
                                        " columns), found " + std::to_string(found) +
                                        (found < nValues ? " (truncated row?)" : "")));
  }
  if (counts.nRows >= 0 && static_cast<std::size_t>(counts.nRows) != table.time.size())
    throw InputError(inputMessage(path, lineRef(lines.lineNumber()),
                                  "the header says nRows=" + std::to_string(counts.nRows) + " but the file has " +
                                      std::to_string(table.time.size()) + " data rows"));

  if (table.time.empty())
    throw InputError(inputMessage(path, lineRef(labelLine), "expected data rows after the label row, found none"));
  const auto nRows = static_cast<Eigen::Index>(table.time.size());
  table.data = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), nRows, static_cast<Eigen::Index>(nData));
  return table;
}

void writeSto(const Table& table, const std::string& path) {
  // A table that cannot be read back is refused before anything is written.
  if (table.data.rows() != table.rows() || table.data.cols() != static_cast<Eigen::Index>(table.labels.size()))
    throw InputError(inputMessage(finalName(path), "", "table data is " + std::to_string(table.data.rows()) + "x" +
                                                std::to_string(table.data.cols()) + " but it has " +
                                                std::to_string(table.time.size()) + " times and " +
                                                std::to_string(table.labels.size()) + " labels"));
  auto badLabel = [](const std::string& label) {
    return label.empty() || label.find_first_of(" \t\r\n\v\f") != std::string::npos;
  };
  // OpenSim's Storage splits the label row on any blank, so a label with a space would shift
  // every column after it (and OpenSim would refuse the file's nColumns).
  if (badLabel(table.timeLabel)) throw InputError(inputMessage(finalName(path), "", "the time label is empty or holds a blank or line end"));
  for (const auto& label : table.labels)
    if (badLabel(label))
      throw InputError(inputMessage(finalName(path), "", "column label " + inQuotes(label) +
                                                  " is empty or holds a blank or line end (OpenSim's Storage splits labels on blanks)"));
  for (std::size_t r = 0; r < table.time.size(); ++r)
    if (!std::isfinite(table.time[r]) || (r > 0 && !(table.time[r] > table.time[r - 1])))
      throw InputError(inputMessage(finalName(path), "", "time is not finite and strictly increasing at row " + std::to_string(r + 1)));

  // Header: the version=1 layout, then the other key=value lines and free comments.
  std::string out;
  const std::string name = table.name.empty() ? std::filesystem::path(path).stem().string() : table.name;
  out += name + "\nversion=1\nnRows=" + std::to_string(table.time.size()) +
         "\nnColumns=" + std::to_string(table.labels.size() + 1) + "\ninDegrees=" + (table.inDegrees ? "yes" : "no") + "\nmyokneeVersion=" + version() + "\n";
  for (const auto& [key, value] : table.header)
    if (!isReservedKey(key)) out += key + "=" + value + "\n";
  for (const auto& comment : table.comments) out += comment + "\n";
  out += "endheader\n" + table.timeLabel;
  for (const auto& label : table.labels) out += "\t" + label;
  out += "\n";

  // Rows, shortest round-trip decimals, one buffer per row.
  AtomicFile file(path);
  auto& stream = file.stream();
  stream.write(out.data(), static_cast<std::streamsize>(out.size()));
  for (Eigen::Index r = 0; r < table.rows(); ++r) {
    out.clear();
    text::appendNumber(out, table.time[static_cast<std::size_t>(r)]);
    for (Eigen::Index c = 0; c < table.data.cols(); ++c) {
      const double v = table.data(r, c);
      if (std::isinf(v))
        throw InputError(inputMessage(finalName(path), "", "infinite value in row " + std::to_string(r + 1) + ", column " +
                                                    inQuotes(table.labels[static_cast<std::size_t>(c)]) +
                                                    " (a result beyond the range of a double: are the inputs' magnitudes right?)"));
      // OpenSim's Storage (the GUI, ExternalLoads, most scripts) keeps one row and zeros from the
      // first NaN on: every writer writes what an undefined quantity is (0 with a flag column).
      if (std::isnan(v))
        throw InputError(inputMessage(finalName(path), "", "undefined (NaN) value in row " + std::to_string(r + 1) + ", column " +
                                                    inQuotes(table.labels[static_cast<std::size_t>(c)]) +
                                                    " (OpenSim's Storage reads no NaN; are the inputs complete?)"));
      out += '\t';
      text::appendNumber(out, v);
    }
    out += '\n';
    stream.write(out.data(), static_cast<std::streamsize>(out.size()));
  }
  file.commit();
}

}  // namespace myoknee::io
