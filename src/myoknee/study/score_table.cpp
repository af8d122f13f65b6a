#include "myoknee/study/score_table.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <charconv>
#include <limits>
#include <fstream>
#include <sstream>

namespace myoknee::study {

const char* scoreCsvHeader() { return "subject,trial,variant,quantity,item,window,metric,value"; }

std::string scoreRowsToCsv(const std::vector<ScoreRow>& rows) {
  std::string out = std::string(scoreCsvHeader()) + "\n";
  for (const auto& r : rows)
    out += fmt::format("{},{},{},{},{},{},{},{}\n", r.subject, r.trial, r.variant, r.quantity, r.item, r.window, r.metric, r.value);
  return out;
}

std::vector<ScoreRow> readScoreCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(inputMessage(path, "", "a readable score table"));
  std::vector<ScoreRow> rows;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line != scoreCsvHeader()) throw InputError(inputMessage(path, "line 1", std::string("the header ") + scoreCsvHeader()));
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() != 8) throw InputError(inputMessage(path, "line " + std::to_string(n), "8 comma-separated fields"));
    ScoreRow r{f[0], f[1], f[2], f[3], f[4], f[5], f[6], 0};
    if (f[7] == "nan" || f[7] == "NaN") r.value = std::numeric_limits<double>::quiet_NaN();
    else {
      const auto res = std::from_chars(f[7].data(), f[7].data() + f[7].size(), r.value);
      if (res.ec != std::errc() || res.ptr != f[7].data() + f[7].size())
        throw InputError(inputMessage(path, "line " + std::to_string(n), "a number in the value field, not '" + f[7] + "'"));
    }
    rows.push_back(std::move(r));
  }
  if (n == 0) throw InputError(inputMessage(path, "", std::string("the header ") + scoreCsvHeader()));
  return rows;
}

}  // namespace myoknee::study
