// Every crash the fuzz targets (fuzz/, fuzz/run) found, as a test: the input, reduced by hand to
// the bytes that matter (the fuzzers mutate files of the shared data, which are not committed),
// run through the reader the target calls, and the clear InputError it now gives (file and place).
#include "myoknee/error.h"
#include "myoknee/io/c3d.h"
#include "myoknee/io/comak_settings.h"
#include "myoknee/io/function_set.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

using myoknee::test::expectInputError;
using myoknee::test::tempDir;
using myoknee::test::writeText;

namespace {

/// Little-endian bytes of a C3D file (Intel processor type).
struct C3dBytes {
  std::string b;
  void i8(int v) { b.push_back(static_cast<char>(v & 0xFF)); }
  void i16(int v) { i8(v); i8(v >> 8); }
  void f32(float f) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, 4);
    for (int k = 0; k < 4; ++k) i8(static_cast<int>(u >> (8 * k)));
  }
  void padTo(std::size_t n) { b.resize(n, '\0'); }
  void group(const std::string& name, int id) {
    i8(static_cast<int>(name.size())), i8(-id), b += name, i16(3), i8(0);
  }
  /// A scalar parameter: an int16 (type 2) or a float (type 4); `last` ends the section.
  void scalarInt(const std::string& name, int group, int v, bool last = false) {
    i8(static_cast<int>(name.size())), i8(group), b += name, i16(last ? 0 : 2 + 2 + 2 + 1), i8(2), i8(0), i16(v), i8(0);
  }
  void scalarFloat(const std::string& name, int group, float v, bool last = false) {
    i8(static_cast<int>(name.size())), i8(group), b += name, i16(last ? 0 : 2 + 2 + 4 + 1), i8(4), i8(0), f32(v), i8(0);
  }
};

/// Header (parameters in block 2, data from block 3, `points` points, frames 1–`frames`, float
/// scale −1, 100 Hz) and the parameter section's preamble; the caller adds the records.
C3dBytes c3dHeader(int points, int frames) {
  C3dBytes w;
  w.i8(2), w.i8(0x50), w.i16(points), w.i16(0), w.i16(1), w.i16(frames), w.i16(0);
  w.f32(-1.0f), w.i16(3), w.i16(0), w.f32(100.0f);
  w.padTo(512);
  w.i8(1), w.i8(0x50), w.i8(1), w.i8(84);
  return w;
}

std::string put(const std::string& test, const std::string& name, const std::string& bytes) {
  const auto path = (tempDir("fuzz-findings-" + test) / name).string();
  writeText(path, bytes);
  return path;
}

}  // namespace

// fuzz_c3d: a float C3D whose residual word (the 4th value of a point) is 1.06e28 was cast to int
// (undefined behaviour, io/c3d.cpp). A residual word holds a 16-bit value: anything else is named.
TEST(FuzzFindings, C3dFloatResidualWordOutOfRange) {
  C3dBytes w = c3dHeader(1, 1);
  w.group("POINT", 1);
  w.scalarInt("USED", 1, 1);
  w.scalarFloat("SCALE", 1, -1.0f, true);
  w.padTo(1024);
  for (float v : {10.0f, 20.0f, 30.0f, 1.06388e28f}) w.f32(v);
  w.padTo(1536);
  const auto path = put("c3d-residual", "residual.c3d", w.b);
  expectInputError([&] { (void)myoknee::io::readC3d(path); },
                   {path + ": byte 1036: ", "frame 1, point uname*1: residual word 1.06388e+28 is not a 16-bit value"});
}

// fuzz_c3d (the same cast in the parameter reads): a float POINT:USED of 1e28 or NaN.
TEST(FuzzFindings, C3dFloatCountParameterOutOfRange) {
  for (const float used : {1e28f, std::nanf("")}) {
    C3dBytes w = c3dHeader(1, 1);
    w.group("POINT", 1);
    w.scalarFloat("USED", 1, used, true);
    w.padTo(1536);
    const auto path = put("c3d-used", "used.c3d", w.b);
    expectInputError([&] { (void)myoknee::io::readC3d(path); }, {path + ": POINT:USED: expected an integer from -32768 to 65535, found "});
  }
}

// The same cast (a number from the file to int) in the XML readers, found by reading them after the
// C3D finding rather than by a fuzzer: a GCVSpline degree or half_order and COMAK's max_iterations
// of 1e300 are named as not whole numbers.
TEST(FuzzFindings, XmlWholeNumbersOutOfRange) {
  const std::string spline = "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\">\n<FunctionSet>\n<objects>\n"
                             "<GCVSpline name=\"knee_tx_r\">\n<x>0 1 2 3 4 5 6 7</x>\n<y>0 1 2 3 4 5 6 7</y>\n";
  const auto degree = put("xml-degree", "functions.xml", spline + "<degree>1e300</degree>\n</GCVSpline>\n</objects>\n</FunctionSet>\n</OpenSimDocument>\n");
  expectInputError([&] { (void)myoknee::io::readFunctionSet(degree); },
                   {degree + ": ", "GCVSpline[@name='knee_tx_r']/degree (line 8): expected a whole number, found 1e300"});
  const auto half = put("xml-half-order", "functions.xml", spline + "<half_order>2147483647</half_order>\n</GCVSpline>\n</objects>\n</FunctionSet>\n</OpenSimDocument>\n");
  expectInputError([&] { (void)myoknee::io::readFunctionSet(half); },
                   {half + ": ", "half_order (line 8): GCVSpline half_order must be 1 to 4, found 2147483647"});
  const auto comak = put("xml-max-iterations", "comak.xml", "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40600\">\n<COMAKTool>\n"
                                                         "<max_iterations>1e300</max_iterations>\n</COMAKTool>\n</OpenSimDocument>\n");
  expectInputError([&] { (void)myoknee::io::readComakSettings(comak); },
                   {comak + ": ", "max_iterations (line 4): expected a whole number, found 1e300"});
}
