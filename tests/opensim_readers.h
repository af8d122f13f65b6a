// What OpenSim 4.5's own readers require of the text files myoknee writes, checked without
// OpenSim: Storage and STOFileAdapter (.sto/.mot) split the label row and the data rows on blanks
// and expect nColumns tokens, each a number (NaN admitted); TRCFileAdapter splits a data row on
// tabs, drops trailing empty fields and expects 2 + 3·NumMarkers of them.
#pragma once

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace myoknee::test {

namespace detail {

inline std::vector<std::string> splitOn(const std::string& line, const std::string& delims, bool keepEmpty) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= line.size()) {
    std::size_t end = line.find_first_of(delims, start);
    if (end == std::string::npos) end = line.size();
    if (keepEmpty || end > start) out.push_back(line.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

/// A token std::stod reads whole (OpenSim parses fields with it): a number, NaN or nan.
inline bool isNumberToken(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace detail

/// "" when OpenSim's Storage/STOFileAdapter would read `path` column for column, else the first
/// problem with its line number.
inline std::string opensimStorageProblem(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  long nColumns = -1, nRows = -1;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("nColumns=", 0) == 0) nColumns = std::atol(line.c_str() + 9);
    if (line.rfind("nRows=", 0) == 0) nRows = std::atol(line.c_str() + 6);
    if (line == "endheader") break;
  }
  if (nColumns < 0) return "no nColumns before endheader";
  if (!std::getline(in, line)) return "no label row";
  ++number;
  const auto labels = detail::splitOn(line, " \t\r", false);
  if (static_cast<long>(labels.size()) != nColumns)
    return "line " + std::to_string(number) + ": " + std::to_string(labels.size()) + " labels, nColumns=" + std::to_string(nColumns);
  long rows = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.find('\t') == std::string::npos) return "line " + std::to_string(number) + ": not tab-separated";
    const auto fields = detail::splitOn(line, "\t", true);
    if (static_cast<long>(fields.size()) != nColumns)
      return "line " + std::to_string(number) + ": " + std::to_string(fields.size()) + " fields, nColumns=" + std::to_string(nColumns);
    for (const auto& f : fields)
      if (!detail::isNumberToken(f)) return "line " + std::to_string(number) + ": field '" + f + "' is not a number or NaN";
    ++rows;
  }
  if (nRows >= 0 && rows != nRows) return std::to_string(rows) + " rows, nRows=" + std::to_string(nRows);
  return "";
}

/// "" when OpenSim's Storage would read `path` whole and as written, else the first problem with
/// its line number. Storage's version=1 layout: a name line, then key=value lines among which
/// version=1, nRows, nColumns and inDegrees (yes/no), then endheader; a label line of nColumns
/// tab-separated labels (none empty, the first time); then nRows rows of nColumns tab-separated
/// numbers, each a token strtod reads whole and finite: OpenSim 4.5.1's Storage keeps one row and
/// zeros from the first NaN on (measured in issue 29), so "nan", "NaN" and "inf" fail here.
inline std::string storageV1Problem(const std::string& path) {
  std::ifstream in(path);
  if (!in) return "cannot open";
  std::string line;
  int number = 0;
  if (!std::getline(in, line) || line.empty() || line.find('=') != std::string::npos) return "line 1: no name line";
  ++number;
  long nColumns = -1, nRows = -1;
  bool version = false, inDegrees = false, endheader = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "endheader") {
      endheader = true;
      break;
    }
    if (line == "version=1") version = true;
    if (line.rfind("nColumns=", 0) == 0) nColumns = std::atol(line.c_str() + 9);
    if (line.rfind("nRows=", 0) == 0) nRows = std::atol(line.c_str() + 6);
    if (line == "inDegrees=yes" || line == "inDegrees=no") inDegrees = true;
  }
  if (!endheader) return "no endheader";
  if (!version) return "no version=1 line";
  if (nColumns < 1 || nRows < 0) return "no nRows/nColumns";
  if (!inDegrees) return "no inDegrees=yes|no";
  if (!std::getline(in, line)) return "no label line";
  ++number;
  const auto labels = detail::splitOn(line, "\t", true);
  if (static_cast<long>(labels.size()) != nColumns)
    return "line " + std::to_string(number) + ": " + std::to_string(labels.size()) + " tab-separated labels, nColumns=" + std::to_string(nColumns);
  for (const auto& l : labels)
    if (l.empty() || l.find_first_of(" \r") != std::string::npos) return "line " + std::to_string(number) + ": label '" + l + "'";
  long rows = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto fields = detail::splitOn(line, "\t", true);
    if (static_cast<long>(fields.size()) != nColumns)
      return "line " + std::to_string(number) + ": " + std::to_string(fields.size()) + " fields, nColumns=" + std::to_string(nColumns);
    for (const auto& f : fields) {
      char* end = nullptr;
      const double v = std::strtod(f.c_str(), &end);
      if (f.empty() || end != f.c_str() + f.size() || !std::isfinite(v))
        return "line " + std::to_string(number) + ": field '" + f + "' is not a finite number";
    }
    ++rows;
  }
  if (rows != nRows) return std::to_string(rows) + " rows, nRows=" + std::to_string(nRows);
  return "";
}

/// "" when OpenSim's TRCFileAdapter would read the .trc at `path`, else the first problem.
inline std::string opensimTrcProblem(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  if (lines.size() < 6) return "fewer than 6 lines";
  const auto keys = detail::splitOn(lines[1], "\t", false), values = detail::splitOn(lines[2], "\t", false);
  long numMarkers = -1;
  for (std::size_t k = 0; k < keys.size() && k < values.size(); ++k)
    if (keys[k] == "NumMarkers") numMarkers = std::atol(values[k].c_str());
  if (numMarkers < 0) return "no NumMarkers";
  const auto names = detail::splitOn(lines[3], "\t", false);
  if (static_cast<long>(names.size()) != 2 + numMarkers)
    return "line 4: " + std::to_string(names.size() - 2) + " marker names, NumMarkers=" + std::to_string(numMarkers);
  for (std::size_t i = 5; i < lines.size(); ++i) {
    if (lines[i].find_first_not_of(" \t\r") == std::string::npos) continue;
    auto fields = detail::splitOn(lines[i], "\t", true);
    while (!fields.empty() && fields.back().empty()) fields.pop_back();  // TRCFileAdapter drops them
    if (static_cast<long>(fields.size()) != 2 + 3 * numMarkers)
      return "line " + std::to_string(i + 1) + ": " + std::to_string(fields.size()) + " columns, expected " +
             std::to_string(2 + 3 * numMarkers);
    for (const auto& f : fields)
      if (!detail::isNumberToken(f)) return "line " + std::to_string(i + 1) + ": field '" + f + "' is not a number or NaN";
  }
  return "";
}

}  // namespace myoknee::test
