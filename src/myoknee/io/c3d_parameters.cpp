// The C3D parameter section (c3d.org, "The parameter section"): a 4-byte preamble, then group
// and parameter records linked by relative pointers, values stored little-endian (Intel).
#include "myoknee/io/c3d.h"

#include "myoknee/error.h"
#include "myoknee/io/text_scan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <map>

namespace myoknee::io {

namespace c3d_detail {

void Bytes::require(std::size_t offset, std::size_t n, const std::string& what) const {
  if (offset > data_.size() || n > data_.size() - offset)
    throw InputError(inputMessage(file_, fmt::format("byte {}", offset),
                                  fmt::format("file ends at byte {} but {} needs {} bytes here (truncated file or a pointer beyond the end)",
                                              data_.size(), what, n)));
}

std::uint16_t Bytes::u16(std::size_t at) const {
  require(at, 2, "a 16-bit word");
  return le16(data_.data() + at);
}

float Bytes::f32(std::size_t at) const {
  require(at, 4, "a float");
  return leFloat(data_.data() + at);
}

float leFloat(const std::uint8_t* p) {
  const std::uint32_t u = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                          (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

namespace {

std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string text(const Bytes& b, std::size_t at, std::size_t n, const std::string& what) {
  b.require(at, n, what);
  return std::string(reinterpret_cast<const char*>(b.ptr(at)), n);
}

}  // namespace

std::vector<C3dParameter> readParameters(const Bytes& b, std::size_t start) {
  // Preamble: reserved, key, number of blocks, processor type (checked by the caller).
  b.require(start, 4, "the parameter section preamble");
  std::map<int, std::string> groupNames;
  std::vector<std::pair<int, C3dParameter>> pending;  // group id, parameter
  std::size_t pos = start + 4;
  std::string previous = "the parameter section start";
  for (;;) {
    if (pos + 2 > b.size())
      throw InputError(inputMessage(b.file(), fmt::format("byte {}", pos),
                                    fmt::format("parameter section truncated after {} (file is {} bytes)", previous, b.size())));
    const int nameLen = b.i8(pos);
    const int id = b.i8(pos + 1);
    if (nameLen == 0 || id == 0) break;  // end of the records
    const std::size_t n = static_cast<std::size_t>(std::abs(nameLen));
    if (pos + 4 + n > b.size())
      throw InputError(inputMessage(b.file(), fmt::format("byte {}", pos),
                                    fmt::format("parameter section truncated in the record after {} (file is {} bytes)", previous, b.size())));
    const std::string name = text::printable(upper(text(b, pos + 2, n, "a parameter name")));
    const std::size_t offsetAt = pos + 2 + n;
    const std::string what = id < 0 ? "group " + name : "parameter " + name;
    const int next = b.u16(offsetAt);
    std::size_t at = offsetAt + 2;
    auto need = [&](std::size_t k, const std::string& part) {
      if (at + k > b.size())
        throw InputError(inputMessage(b.file(), fmt::format("byte {} ({})", at, what),
                                      fmt::format("parameter section truncated: {} needs {} bytes, file is {} bytes", part, k, b.size())));
    };
    if (id < 0) {
      need(1, "the description length");
      const std::size_t dl = b.u8(at);
      need(1 + dl, "the description");
      groupNames[-id] = name;
    } else {
      C3dParameter p;
      p.name = name;
      p.locked = nameLen < 0;
      p.offset = pos;
      need(2, "the type and dimensions");
      p.type = b.i8(at);
      const int nd = b.u8(at + 1);
      if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
        throw InputError(inputMessage(b.file(), fmt::format("byte {} ({})", at, what),
                                      fmt::format("data type {} is not -1, 1, 2 or 4", p.type)));
      at += 2;
      need(nd, "the dimensions");
      std::size_t total = 1;
      for (int d = 0; d < nd; ++d) {
        p.dims.push_back(b.u8(at + d));
        total *= static_cast<std::size_t>(p.dims.back());
      }
      at += nd;
      const std::size_t size = total * static_cast<std::size_t>(std::abs(p.type));
      need(size, "the values");
      p.bytes.assign(b.ptr(at), b.ptr(at) + size);
      at += size;
      need(1, "the description length");
      const std::size_t dl = b.u8(at);
      need(1 + dl, "the description");
      p.description = text(b, at + 1, dl, what);
      pending.emplace_back(id, std::move(p));
    }
    previous = what;
    if (next == 0) break;  // the last record
    pos = offsetAt + static_cast<std::size_t>(next);
  }
  std::vector<C3dParameter> out;
  out.reserve(pending.size());
  for (auto& [gid, p] : pending) {
    const auto g = groupNames.find(gid);
    p.group = g != groupNames.end() ? g->second : fmt::format("GROUP{}", gid);
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace c3d_detail

std::size_t C3dParameter::count() const {
  std::size_t n = 1;
  for (int d : dims) n *= static_cast<std::size_t>(d);
  return n;
}

double C3dParameter::number(std::size_t i) const {
  const std::uint8_t* p = bytes.data();
  switch (type) {
    case 1: return bytes.at(i);
    case 2:
      if (2 * i + 2 > bytes.size()) break;
      return static_cast<std::int16_t>(c3d_detail::le16(p + 2 * i));
    case 4:
      if (4 * i + 4 > bytes.size()) break;
      return c3d_detail::leFloat(p + 4 * i);
    default:
      throw InputError(fmt::format("C3D parameter {}:{} holds characters, not numbers", group, name));
  }
  throw InputError(fmt::format("C3D parameter {}:{} has no value {}", group, name, i + 1));
}

std::vector<double> C3dParameter::numbers() const {
  const std::size_t n = type == 0 ? 0 : bytes.size() / static_cast<std::size_t>(std::abs(type));
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = number(i);
  return v;
}

std::vector<std::string> C3dParameter::strings() const {
  if (type != -1) throw InputError(fmt::format("C3D parameter {}:{} holds numbers, not characters", group, name));
  const std::string all(bytes.begin(), bytes.end());
  const std::size_t len = dims.empty() ? all.size() : static_cast<std::size_t>(dims[0]);
  std::vector<std::string> out;
  if (len == 0) return out;
  for (std::size_t at = 0; at + len <= all.size(); at += len) {
    std::string s = all.substr(at, len);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
    out.push_back(s);
  }
  return out;
}

const C3dParameter* C3dFile::find(const std::string& group, const std::string& name) const {
  const std::string g = c3d_detail::upper(group), n = c3d_detail::upper(name);
  for (const auto& p : parameters)
    if (p.group == g && p.name == n) return &p;
  return nullptr;
}

}  // namespace myoknee::io
