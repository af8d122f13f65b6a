#include "myoknee/io/score_table.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/text_scan.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

namespace myoknee::io {

namespace {

constexpr const char* kHeader = "subject,trial,variant,quantity,item,window,metric,value";

bool isOneOf(const std::string& s, const std::vector<std::string>& list) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

std::string joined(const std::vector<std::string>& list) {
  std::string out;
  for (const auto& s : list) out += (out.empty() ? "" : "|") + s;
  return out;
}

}  // namespace

const std::vector<std::string>& scoreQuantities() {
  static const std::vector<std::string> v{"contact_force", "excitation", "moment"};
  return v;
}
const std::vector<std::string>& scoreWindows() {
  static const std::vector<std::string> v{"whole", "first_peak", "second_peak"};
  return v;
}
const std::vector<std::string>& scoreMetrics() {
  static const std::vector<std::string> v{"rmse", "rmse_bw", "r2", "peak_error", "peak_estimate", "peak_reference"};
  return v;
}

ScoreTable readScoreTable(const std::string& path) {
  const std::string content = text::readFile(path);
  text::LineReader reader(content);
  ScoreTable table;
  table.source = path;
  std::map<std::array<std::string, 7>, int> seen;
  bool header = false;
  std::string_view line;
  while (reader.next(line)) {
    const std::string where = text::lineRef(reader.lineNumber());
    if (text::isBlank(line)) continue;
    if (!header) {
      if (text::trim(line) != kHeader)
        throw InputError(inputMessage(path, where, std::string("expected the header '") + kHeader + "', found '" + text::printable(text::trim(line)) + "'"));
      header = true;
      continue;
    }
    std::vector<std::string> f;
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      f.emplace_back(text::trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (f.size() != 8)
      throw InputError(inputMessage(path, where, "expected 8 comma-separated fields (" + std::string(kHeader) + "), got " +
                                                     std::to_string(f.size())));
    static const std::array<const char*, 7> names{"subject", "trial", "variant", "quantity", "item", "window", "metric"};
    for (size_t i = 0; i < 7; ++i)
      if (f[i].empty()) throw InputError(inputMessage(path, where, std::string("empty ") + names[i]));
    if (!isOneOf(f[3], scoreQuantities()))
      throw InputError(inputMessage(path, where, "quantity " + joined(scoreQuantities()) + " (got '" + f[3] + "')"));
    if (!isOneOf(f[5], scoreWindows()))
      throw InputError(inputMessage(path, where, "window " + joined(scoreWindows()) + " (got '" + f[5] + "')"));
    if (!isOneOf(f[6], scoreMetrics()))
      throw InputError(inputMessage(path, where, "metric " + joined(scoreMetrics()) + " (got '" + f[6] + "')"));
    double v = std::nan("");
    if (!f[7].empty()) {
      if (text::parseDouble(f[7], v) != text::NumberStatus::ok)
        throw InputError(inputMessage(path, where, "value: a number, nan or empty (got " + text::inQuotes(f[7]) + ")"));
      if (std::isinf(v)) throw InputError(inputMessage(path, where, "value: a finite number or nan (got " + f[7] + ")"));
    }
    const std::array<std::string, 7> key{f[0], f[1], f[2], f[3], f[4], f[5], f[6]};
    const auto [it, fresh] = seen.emplace(key, reader.lineNumber());
    if (!fresh) throw InputError(inputMessage(path, where, "the same subject, trial, variant, quantity, item, window and metric as line " +
                                                               std::to_string(it->second)));
    table.rows.push_back({f[0], f[1], f[2], f[3], f[4], f[5], f[6], v, reader.lineNumber()});
  }
  if (!header) throw InputError(inputMessage(path, "", std::string("empty file; expected the header '") + kHeader + "'"));
  return table;
}

void writeScoreTable(const ScoreTable& table, const std::string& path) {
  std::string out = std::string(kHeader) + "\n";
  for (const ScoreRow& r : table.rows) {
    for (const std::string* s : {&r.subject, &r.trial, &r.variant, &r.quantity, &r.item, &r.window, &r.metric}) {
      if (s->find_first_of(",\"\r\n") != std::string::npos)
        throw InputError(inputMessage(finalName(path), "", "a score name without comma, quote or line end (got " + text::inQuotes(*s) + ")"));
      out += *s + ",";
    }
    if (std::isnan(r.value)) out += "nan";
    else text::appendNumber(out, r.value);
    out += "\n";
  }
  AtomicFile file(path);
  file.stream() << out;
  file.commit();
}

}  // namespace myoknee::io
