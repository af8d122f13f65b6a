// TEMPORARY: replaced by table.cpp on merge.
//
// A minimal stand-in for the Table / readSto implementation that is being written on another
// branch, so that the ExternalLoads reader and its tests can run on branch io-loads-mesh.
// It reads version=1 (name line first) and version=3 (key=value lines first) headers ending in
// `endheader`, a label row, and whitespace-separated numbers. Delete this file when table.cpp
// is merged; nothing else depends on its internals.
#include "myoknee/error.h"
#include "myoknee/io/table.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace myoknee::io {

int Table::column(const std::string& label) const {
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label) return static_cast<int>(i);
  return -1;
}

int Table::requireColumn(const std::string& label) const {
  const int c = column(label);
  if (c < 0) throw InputError(inputMessage(source, "column \"" + label + "\"", "no such column"));
  return c;
}

Table readSto(const std::string& path, bool allowNaN) {
  std::ifstream in(path);
  if (!in) throw InputError(inputMessage(path, "", "cannot open file"));
  Table t;
  t.source = path;
  std::string line;
  int lineNo = 0;
  bool ended = false;

  // Header: an optional name line, key=value lines, free lines, up to endheader.
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "endheader") { ended = true; break; }
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      if (lineNo == 1) t.name = line; else t.comments.push_back(line);
      continue;
    }
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "inDegrees") t.inDegrees = (value == "yes");
    else t.header[key] = value;
  }
  if (!ended) throw InputError(inputMessage(path, "line " + std::to_string(lineNo), "expected endheader"));

  // Label row: the first label is time.
  if (!std::getline(in, line)) throw InputError(inputMessage(path, "after endheader", "expected a label row"));
  ++lineNo;
  {
    std::istringstream ls(line);
    std::string label;
    bool first = true;
    while (ls >> label) {
      if (!first) t.labels.push_back(label);
      first = false;
    }
  }
  const std::size_t nCols = t.labels.size() + 1;

  // Data rows.
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++lineNo;
    const char* p = line.c_str();
    std::size_t n = 0;
    for (;;) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) break;
      if (v != v && (!allowNaN || n == 0))
        throw InputError(inputMessage(path, "line " + std::to_string(lineNo), "NaN value"));
      values.push_back(v);
      ++n;
      p = end;
    }
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (*p != '\0') throw InputError(inputMessage(path, "line " + std::to_string(lineNo), "expected a number"));
    if (n == 0) continue;
    if (n != nCols)
      throw InputError(inputMessage(path, "line " + std::to_string(lineNo),
                                    "expected " + std::to_string(nCols) + " values, found " + std::to_string(n)));
  }

  // Copy into the table.
  const std::size_t nRows = values.size() / nCols;
  t.time.resize(nRows);
  t.data.resize(static_cast<Eigen::Index>(nRows), static_cast<Eigen::Index>(nCols - 1));
  for (std::size_t r = 0; r < nRows; ++r) {
    t.time[r] = values[r * nCols];
    for (std::size_t c = 1; c < nCols; ++c)
      t.data(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c - 1)) = values[r * nCols + c];
  }
  return t;
}

}  // namespace myoknee::io
