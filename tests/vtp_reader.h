// A test-side reader of the binary .vtp pressure maps (VTK XML PolyData, arrays appended with
// UInt64 headers, raw or compressed by vtkZLibDataCompressor): parses the XML head, follows each
// DataArray's offset into <AppendedData>, inflates the blocks (zlib's uncompress, independent of
// the writer's code) and decodes the bytes, so tests check what a VTK reader would find without VTK.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <map>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include <zlib.h>

namespace myoknee::test {

struct VtpArrays {
  long numberOfPoints = -1, numberOfPolys = -1;
  std::map<std::string, std::vector<double>> arrays;  ///< by Name ("Points" for the points), as doubles
  std::map<std::string, std::string> types;           ///< VTK type of each array
  std::string head;                                   ///< the XML before the appended bytes
  bool compressed = false;                            ///< compressor="vtkZLibDataCompressor"
  std::uint64_t compressedBytes = 0, rawBytes = 0;    ///< the arrays' appended sizes: as stored, inflated
};

inline std::string xmlAttribute(const std::string& element, const std::string& name) {
  const std::regex re("\\b" + name + "=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(element, m, re)) return {};
  return m[1];
}

/// The number of <DataSet> entries of a .pvd collection.
inline std::size_t pvdDataSetCount(const std::string& pvd) {
  std::size_t n = 0;
  for (auto p = pvd.find("<DataSet "); p != std::string::npos; p = pvd.find("<DataSet ", p + 1)) ++n;
  return n;
}

/// Throws std::runtime_error when the file is not what writeContactVtp writes.
inline VtpArrays decodeVtp(const std::string& bytes) {
  VtpArrays out;
  const std::string open = "<AppendedData encoding=\"raw\">";
  const size_t at = bytes.find(open);
  if (at == std::string::npos) throw std::runtime_error("no raw AppendedData");
  const size_t underscore = bytes.find('_', at + open.size());
  if (underscore == std::string::npos) throw std::runtime_error("no '_' opening the appended data");
  out.head = bytes.substr(0, at);
  if (xmlAttribute(out.head, "header_type") != "UInt64" || xmlAttribute(out.head, "byte_order") != "LittleEndian")
    throw std::runtime_error("expected header_type UInt64, LittleEndian");
  const size_t base = underscore + 1;
  const std::string compressor = xmlAttribute(out.head, "compressor");
  if (!compressor.empty() && compressor != "vtkZLibDataCompressor") throw std::runtime_error("unexpected compressor " + compressor);
  out.compressed = !compressor.empty();
  std::smatch m;
  if (!std::regex_search(out.head, m, std::regex("<Piece[^>]*>"))) throw std::runtime_error("no Piece");
  out.numberOfPoints = std::stol(xmlAttribute(m[0], "NumberOfPoints"));
  out.numberOfPolys = std::stol(xmlAttribute(m[0], "NumberOfPolys"));
  const std::regex arrayRe("<DataArray[^>]*/>");
  size_t end = base;
  for (auto it = std::sregex_iterator(out.head.begin(), out.head.end(), arrayRe); it != std::sregex_iterator(); ++it) {
    const std::string e = (*it)[0];
    std::string name = xmlAttribute(e, "Name");
    if (name.empty()) name = "Points";
    if (xmlAttribute(e, "format") != "appended") throw std::runtime_error(name + ": not appended");
    const size_t offset = base + std::stoull(xmlAttribute(e, "offset"));
    std::uint64_t n = 0;
    if (offset + 8 > bytes.size()) throw std::runtime_error(name + ": offset past the end");
    std::memcpy(&n, bytes.data() + offset, 8);
    const char* p = nullptr;
    std::string inflated;
    if (!out.compressed) {
      if (offset + 8 + n > bytes.size()) throw std::runtime_error(name + ": block past the end");
      p = bytes.data() + offset + 8;
      end = std::max<size_t>(end, offset + 8 + n);
      out.compressedBytes += 8 + n;
      out.rawBytes += 8 + n;
    } else {
      // [blocks, block size, partial last block size (0: full), compressed size per block], then the blocks.
      std::uint64_t blockSize = 0, last = 0;
      if (offset + 24 + 8 * n > bytes.size()) throw std::runtime_error(name + ": compression header past the end");
      std::memcpy(&blockSize, bytes.data() + offset + 8, 8);
      std::memcpy(&last, bytes.data() + offset + 16, 8);
      size_t at = offset + 24 + 8 * n;
      for (std::uint64_t b = 0; b < n; ++b) {
        std::uint64_t packed = 0;
        std::memcpy(&packed, bytes.data() + offset + 24 + 8 * b, 8);
        if (at + packed > bytes.size()) throw std::runtime_error(name + ": compressed block past the end");
        uLongf size = static_cast<uLongf>(b + 1 == n && last != 0 ? last : blockSize);
        const uLongf expected = size;
        std::string block(size, '\0');
        if (uncompress(reinterpret_cast<Bytef*>(block.data()), &size, reinterpret_cast<const Bytef*>(bytes.data() + at),
                       static_cast<uLong>(packed)) != Z_OK || size != expected)
          throw std::runtime_error(name + ": a block does not inflate to its size");
        inflated += block;
        at += packed;
      }
      out.compressedBytes += at - offset;
      out.rawBytes += 8 + inflated.size();
      end = std::max<size_t>(end, at);
      n = inflated.size();
      p = inflated.data();
    }
    const std::string type = xmlAttribute(e, "type");
    std::vector<double> values;
    if (type == "Float32") {
      for (std::uint64_t i = 0; i < n / 4; ++i) { float f; std::memcpy(&f, p + 4 * i, 4); values.push_back(f); }
    } else if (type == "Float64") {
      for (std::uint64_t i = 0; i < n / 8; ++i) { double d; std::memcpy(&d, p + 8 * i, 8); values.push_back(d); }
    } else if (type == "Int32") {
      for (std::uint64_t i = 0; i < n / 4; ++i) { std::int32_t k; std::memcpy(&k, p + 4 * i, 4); values.push_back(k); }
    } else {
      throw std::runtime_error(name + ": unexpected type " + type);
    }
    out.arrays[name] = std::move(values);
    out.types[name] = type;
  }
  if (bytes.compare(end, std::string::npos, "\n  </AppendedData>\n</VTKFile>\n") != 0)
    throw std::runtime_error("the appended data is not followed by </AppendedData></VTKFile>");
  return out;
}

}  // namespace myoknee::test
