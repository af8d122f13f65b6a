#include "myoknee/io/text_scan.h"

#include "myoknee/error.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>

namespace myoknee::io::text {

std::string readFile(const std::string& path) {
  // One read of the whole file: the parsers then work on string_views into it.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw InputError(inputMessage(path, "", "cannot open file"));
  // Size the buffer once from the file size, then read until the end (the size may be stale).
  std::string content;
  if (std::fseek(file.get(), 0, SEEK_END) == 0) {
    const long size = std::ftell(file.get());
    if (size > 0) content.reserve(static_cast<std::size_t>(size));
    std::rewind(file.get());
  }
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) content.append(buffer, n);
  if (std::ferror(file.get())) throw InputError(inputMessage(path, "", "cannot read file"));
  return content;
}

bool LineReader::next(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  std::size_t end = text_.find('\n', pos_);
  if (end == std::string_view::npos) end = text_.size();
  line = text_.substr(pos_, end - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = end + 1;
  ++number_;
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view nextToken(std::string_view& s) {
  constexpr std::string_view whiteSpace = " \t\r\n\f\v";
  const std::size_t begin = std::min(s.find_first_not_of(whiteSpace), s.size());
  const std::size_t end = std::min(s.find_first_of(whiteSpace, begin), s.size());
  const std::string_view token = s.substr(begin, end - begin);
  s.remove_prefix(end);
  return token;
}

namespace {

// from_chars rejects a leading '+', which other writers sometimes emit.
std::string_view withoutPlus(std::string_view s) {
  if (s.size() > 1 && s.front() == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  return s;
}

}  // namespace

NumberStatus parseDouble(std::string_view s, double& value) {
  s = withoutPlus(s);
  const char* first = s.data();
  const char* last = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range && ptr == last) return NumberStatus::outOfRange;
  if (ec != std::errc() || ptr != last || s.empty()) return NumberStatus::notANumber;
  return NumberStatus::ok;
}

bool parseInteger(std::string_view s, long& value) {
  s = withoutPlus(s);
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && ptr == s.data() + s.size() && !s.empty();
}

bool parseCount(std::string_view s, long& value) {
  s = trim(s);
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && ptr == s.data() + s.size() && !s.empty() && value >= 0;
}

std::string lineRef(int number) { return "line " + std::to_string(number); }

int lineAtOffset(std::string_view content, std::ptrdiff_t offset) {
  const std::size_t end = offset < 0 ? 0 : std::min(content.size(), static_cast<std::size_t>(offset));
  int line = 1;
  for (std::size_t i = 0; i < end; ++i) line += content[i] == '\n' ? 1 : 0;
  return line;
}

std::string printable(std::string_view s) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (u >= 0x20 && u < 0x7f) out += ch;
    else out += std::string("\\x") + hex[u >> 4] + hex[u & 15];
  }
  return out;
}

void appendNumber(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "NaN";
    return;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, result.ptr);
}

std::size_t capacityHint(long count, std::size_t bytes, std::size_t minBytesPerItem) {
  if (count <= 0) return 0;
  const std::size_t fits = bytes / std::max<std::size_t>(1, minBytesPerItem) + 1;
  return std::min(static_cast<std::size_t>(count), fits);
}

}  // namespace myoknee::io::text
