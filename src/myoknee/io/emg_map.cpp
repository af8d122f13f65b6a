#include "myoknee/io/emg_map.h"

#include "myoknee/error.h"
#include "myoknee/io/text_scan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

namespace myoknee::io {

std::vector<std::string> EmgMap::channels() const {
  std::vector<std::string> out;
  for (const EmgMapEntry& e : entries)
    if (std::find(out.begin(), out.end(), e.channel) == out.end()) out.push_back(e.channel);
  return out;
}

std::vector<std::string> EmgMap::muscles() const {
  std::vector<std::string> out;
  for (const EmgMapEntry& e : entries)
    if (std::find(out.begin(), out.end(), e.muscle) == out.end()) out.push_back(e.muscle);
  return out;
}

Table excitationsPerMuscle(const EmgMap& map, const Table& channels) {
  Table out;
  out.name = channels.name;
  out.source = channels.source;
  out.time = channels.time;
  out.labels = map.muscles();
  out.data = Eigen::MatrixXd::Zero(channels.rows(), static_cast<Eigen::Index>(out.labels.size()));
  for (const EmgMapEntry& e : map.entries) {
    const auto m = std::find(out.labels.begin(), out.labels.end(), e.muscle) - out.labels.begin();
    out.data.col(m) += e.weight * channels.data.col(channels.requireColumn(e.channel));
  }
  return out;
}

Table muscleExcitations(const Table& emg, const EmgMap* given, const std::vector<std::string>& muscles,
                        std::vector<std::string>& warnings) {
  const std::set<std::string> known(muscles.begin(), muscles.end());
  EmgMap map;
  if (given) {
    map = *given;
  } else {
    // Per-muscle excitations: the columns that are muscles map to themselves.
    map.source = emg.source;
    std::vector<std::string> others;
    for (const auto& l : emg.labels) {
      if (known.count(l)) map.entries.push_back({l, l, 0});
      else others.push_back(l);
    }
    if (map.entries.empty())
      throw InputError(inputMessage(emg.source, "column labels",
                                    "per-muscle excitations named as the model's muscles (as `myoknee emg` writes them), "
                                    "or a channel → muscle map (.csv) for EMG channels"));
    if (!others.empty()) {
      std::string list;
      for (const auto& o : others) list += (list.empty() ? "" : " ") + o;
      warnings.push_back(fmt::format("{}: {} columns are not muscles of the model and are not used: {}", emg.source, others.size(), list));
    }
  }
  for (const EmgMapEntry& en : map.entries) {
    if (!known.count(en.muscle))
      throw InputError(inputMessage(map.source, "line " + std::to_string(en.line), "a muscle of the model (got '" + en.muscle + "')"));
    const int c = emg.requireColumn(en.channel);
    for (Eigen::Index r = 0; r < emg.rows(); ++r)
      if (std::isnan(emg.data(r, c)))
        throw InputError(inputMessage(emg.source, fmt::format("channel {} at t = {}", en.channel, emg.time[static_cast<size_t>(r)]),
                                      "a number, not NaN"));
  }
  Table out = excitationsPerMuscle(map, emg);
  out.name = "EMG excitations";
  return out;
}

Table readMuscleExcitations(const std::string& emgFile, const std::string& mapFile, const std::vector<std::string>& muscles,
                            std::vector<std::string>& warnings) {
  const Table emg = readSto(emgFile, true);
  if (mapFile.empty()) return muscleExcitations(emg, nullptr, muscles, warnings);
  const EmgMap map = readEmgMap(mapFile);
  return muscleExcitations(emg, &map, muscles, warnings);
}

EmgMap readEmgMap(const std::string& path) {
  const std::string content = text::readFile(path);
  text::LineReader reader(content);
  EmgMap map;
  map.source = path;
  std::map<std::string, int> muscleLine;
  bool header = false, weighted = false;
  std::string_view line;
  std::vector<std::string> fields;
  while (reader.next(line)) {
    const std::string where = "line " + std::to_string(reader.lineNumber());
    line = text::trim(line);
    if (line.empty() || line.front() == '#') continue;
    fields.clear();
    for (std::size_t start = 0;;) {
      const std::size_t comma = line.find(',', start);
      fields.emplace_back(text::trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (!header) {
      weighted = fields.size() == 3 && fields[2] == "weight";
      if (fields.size() < 2 || fields.size() > 3 || fields[0] != "emg_channel" || fields[1] != "muscle" || (fields.size() == 3 && !weighted))
        throw InputError(inputMessage(path, where, "expected the header 'emg_channel,muscle' or 'emg_channel,muscle,weight', found '" +
                                                       text::printable(text::trim(line)) + "'"));
      header = true;
      continue;
    }
    if (fields.size() != (weighted ? 3u : 2u))
      throw InputError(inputMessage(path, where, weighted ? "expected three comma-separated fields: emg_channel,muscle,weight"
                                                          : "expected two comma-separated fields: emg_channel,muscle"));
    const std::string& channel = fields[0];
    const std::string& muscle = fields[1];
    if (channel.empty() || muscle.empty()) throw InputError(inputMessage(path, where, "empty channel or muscle name"));
    double weight = 1;
    if (weighted && (text::parseDouble(fields[2], weight) != text::NumberStatus::ok || !std::isfinite(weight) || !(weight > 0)))
      throw InputError(inputMessage(path, where, "expected a weight > 0, found '" + fields[2] + "'"));
    const auto [it, fresh] = muscleLine.emplace(muscle, reader.lineNumber());
    if (!fresh && !weighted)
      throw InputError(inputMessage(path, where, "muscle '" + muscle + "' is already mapped on line " + std::to_string(it->second) +
                                                     " (a weight column, emg_channel,muscle,weight, combines channels)"));
    for (const EmgMapEntry& e : map.entries)
      if (e.muscle == muscle && e.channel == channel)
        throw InputError(inputMessage(path, where, "channel '" + channel + "' is already mapped to muscle '" + muscle + "' on line " +
                                                       std::to_string(e.line)));
    map.entries.push_back({channel, muscle, reader.lineNumber(), weight});
  }
  if (!header) throw InputError(inputMessage(path, "", "empty file; expected the header 'emg_channel,muscle'"));
  if (map.entries.empty()) throw InputError(inputMessage(path, "", "no channel → muscle rows"));
  return map;
}

}  // namespace myoknee::io
