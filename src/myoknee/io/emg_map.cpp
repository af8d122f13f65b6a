#include "myoknee/io/emg_map.h"

#include "myoknee/error.h"
#include "myoknee/io/text_scan.h"

#include <algorithm>
#include <map>

namespace myoknee::io {

std::vector<std::string> EmgMap::channels() const {
  std::vector<std::string> out;
  for (const EmgMapEntry& e : entries)
    if (std::find(out.begin(), out.end(), e.channel) == out.end()) out.push_back(e.channel);
  return out;
}

EmgMap readEmgMap(const std::string& path) {
  const std::string content = text::readFile(path);
  text::LineReader reader(content);
  EmgMap map;
  map.source = path;
  std::map<std::string, int> muscleLine;
  bool header = false;
  std::string_view line;
  while (reader.next(line)) {
    const std::string where = "line " + std::to_string(reader.lineNumber());
    line = text::trim(line);
    if (line.empty() || line.front() == '#') continue;
    const auto comma = line.find(',');
    if (comma == std::string_view::npos || line.find(',', comma + 1) != std::string_view::npos)
      throw InputError(inputMessage(path, where, "expected two comma-separated fields: emg_channel,muscle"));
    const std::string channel(text::trim(line.substr(0, comma)));
    const std::string muscle(text::trim(line.substr(comma + 1)));
    if (!header) {
      if (channel != "emg_channel" || muscle != "muscle")
        throw InputError(inputMessage(path, where, "expected the header 'emg_channel,muscle'"));
      header = true;
      continue;
    }
    if (channel.empty() || muscle.empty()) throw InputError(inputMessage(path, where, "empty channel or muscle name"));
    const auto [it, fresh] = muscleLine.emplace(muscle, reader.lineNumber());
    if (!fresh)
      throw InputError(inputMessage(path, where, "muscle '" + muscle + "' is already mapped on line " + std::to_string(it->second)));
    map.entries.push_back({channel, muscle, reader.lineNumber()});
  }
  if (!header) throw InputError(inputMessage(path, "", "empty file; expected the header 'emg_channel,muscle'"));
  if (map.entries.empty()) throw InputError(inputMessage(path, "", "no channel → muscle rows"));
  return map;
}

}  // namespace myoknee::io
