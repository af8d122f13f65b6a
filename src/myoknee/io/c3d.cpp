// C3D reader: header (512 bytes of 16-bit words), parameters (c3d_parameters.cpp), then the data
// section, one record per frame: 4 words per point (x, y, z, residual/camera word), then the
// analog samples of that frame, sample by sample, channel by channel (c3d.org, "The data section").
#include "myoknee/io/c3d.h"

#include "myoknee/error.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>

namespace myoknee::io {

using c3d_detail::Bytes;

namespace {

constexpr std::size_t kBlock = 512;

std::vector<std::uint8_t> readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(inputMessage(path, "", "cannot open the file"));
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Strings of a parameter and of its continuations GROUP:NAME2, NAME3... (for > 255 entries).
std::vector<std::string> strings(const C3dFile& f, const std::string& g, const std::string& n) {
  std::vector<std::string> out;
  for (int k = 1;; ++k) {
    const C3dParameter* p = f.find(g, k == 1 ? n : n + std::to_string(k));
    if (!p) break;
    const auto s = p->strings();
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

std::vector<double> numbers(const C3dFile& f, const std::string& g, const std::string& n) {
  std::vector<double> out;
  for (int k = 1;; ++k) {
    const C3dParameter* p = f.find(g, k == 1 ? n : n + std::to_string(k));
    if (!p) break;
    const auto s = p->numbers();
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

double scalar(const C3dFile& f, const std::string& g, const std::string& n, double fallback) {
  const C3dParameter* p = f.find(g, n);
  return p && p->type != -1 && !p->bytes.empty() ? p->number(0) : fallback;
}

// A count or index parameter (stored as bytes, int16 or float): `fallback` when absent. A value
// that is not a finite number in [lo, hi] is an error naming the parameter (a float of 1e28 cast to
// int is undefined behaviour). Counts above 32767 are stored as negative int16: hi 65535 with
// `wrap` adds 65536 to a negative value.
int integer(const C3dFile& f, const std::string& g, const std::string& n, int fallback, double lo, double hi, bool wrap = false) {
  const double v = scalar(f, g, n, fallback);
  if (!(v >= lo && v <= hi))
    throw InputError(inputMessage(f.source, g + ":" + n, fmt::format("expected an integer from {} to {}, found {:g}", lo, hi, v)));
  const int i = static_cast<int>(v);
  return wrap && i < 0 ? i + 65536 : i;
}

// A 32-bit frame number stored as two unsigned 16-bit words, low word first (TRIAL group).
int trialField(const C3dParameter* p) {
  if (!p || p->type != 2 || p->bytes.size() < 4) return -1;
  return static_cast<int>(c3d_detail::le16(p->bytes.data()) + 65536u * c3d_detail::le16(p->bytes.data() + 2));
}

void readHeaderEvents(const Bytes& b, C3dFile& f) {
  // Word 150 (1-based) holds the event count; times from word 153, labels from word 199.
  const int count = b.i16(2 * 150);
  if (count <= 0 || count > 18) return;
  for (int e = 0; e < count; ++e) {
    C3dEvent ev;
    ev.time = b.f32(2 * 152 + 4 * e);
    const std::string raw(reinterpret_cast<const char*>(b.ptr(2 * 198 + 4 * e)), 4);
    ev.label = raw.substr(0, raw.find_last_not_of(std::string(" \0", 2)) + 1);
    ev.fromHeader = true;
    f.events.push_back(ev);
  }
}

void readEvents(C3dFile& f) {
  const int used = integer(f, "EVENT", "USED", 0, -32768, 65535, true);
  if (used <= 0) return;
  const auto times = numbers(f, "EVENT", "TIMES");
  const auto labels = strings(f, "EVENT", "LABELS");
  const auto contexts = strings(f, "EVENT", "CONTEXTS");
  const auto descriptions = strings(f, "EVENT", "DESCRIPTIONS");
  if (times.size() < 2 * static_cast<std::size_t>(used))
    throw InputError(inputMessage(f.source, "EVENT:TIMES", fmt::format("{} values for EVENT:USED = {} events (expected 2 per event: minutes, seconds)", times.size(), used)));
  for (int e = 0; e < used; ++e) {
    C3dEvent ev;
    ev.time = 60.0 * times[2 * e] + times[2 * e + 1];
    if (e < static_cast<int>(labels.size())) ev.label = labels[e];
    if (e < static_cast<int>(contexts.size())) ev.context = contexts[e];
    if (e < static_cast<int>(descriptions.size())) ev.description = descriptions[e];
    f.events.push_back(ev);
  }
}

void readForcePlates(C3dFile& f) {
  const int used = integer(f, "FORCE_PLATFORM", "USED", 0, -32768, 65535, true);
  if (used <= 0) return;
  const std::string& src = f.source;
  const auto types = numbers(f, "FORCE_PLATFORM", "TYPE");
  const C3dParameter* channel = f.find("FORCE_PLATFORM", "CHANNEL");
  const auto corners = numbers(f, "FORCE_PLATFORM", "CORNERS");
  const auto origin = numbers(f, "FORCE_PLATFORM", "ORIGIN");
  const auto cal = numbers(f, "FORCE_PLATFORM", "CAL_MATRIX");
  if (types.size() < static_cast<std::size_t>(used) || !channel || corners.size() < 12u * used || origin.size() < 3u * used)
    throw InputError(inputMessage(src, "FORCE_PLATFORM", fmt::format("USED = {} but TYPE, CHANNEL, CORNERS (3×4 each) or ORIGIN (3 each) has fewer entries", used)));
  const auto ch = channel->numbers();
  const int perPlate = channel->dims.empty() ? 6 : channel->dims[0];
  for (int p = 0; p < used; ++p) {
    C3dForcePlate plate;
    if (!(types[p] >= 1 && types[p] <= 4))
      throw InputError(inputMessage(src, fmt::format("FORCE_PLATFORM:TYPE({})", p + 1), fmt::format("type {} is not supported (1–4)", types[p])));
    plate.type = static_cast<int>(types[p]);
    const int nch = plate.type == 3 ? 8 : 6;
    if (perPlate < nch || ch.size() < static_cast<std::size_t>(perPlate) * (p + 1))
      throw InputError(inputMessage(src, "FORCE_PLATFORM:CHANNEL", fmt::format("plate {} of type {} needs {} channels", p + 1, plate.type, nch)));
    for (int c = 0; c < nch; ++c) {
      const double v = ch[perPlate * p + c];
      if (!(v >= 1 && v <= static_cast<double>(f.analog.cols())))
        throw InputError(inputMessage(src, fmt::format("FORCE_PLATFORM:CHANNEL({},{})", c + 1, p + 1),
                                      fmt::format("channel {} is not among the {} analog channels", v, f.analog.cols())));
      const int k = static_cast<int>(v) - 1;
      plate.channels.push_back(k);
    }
    for (int c = 0; c < 4; ++c)
      for (int i = 0; i < 3; ++i) plate.corners(i, c) = corners[12 * p + 3 * c + i];
    plate.origin = Eigen::Vector3d(origin[3 * p], origin[3 * p + 1], origin[3 * p + 2]);
    if (plate.type == 4) {
      const C3dParameter* cp = f.find("FORCE_PLATFORM", "CAL_MATRIX");
      const int n = cp && cp->dims.size() >= 2 ? cp->dims[0] : 6;
      if (cal.size() < static_cast<std::size_t>(n * n) * (p + 1) || n != 6)
        throw InputError(inputMessage(src, "FORCE_PLATFORM:CAL_MATRIX", fmt::format("plate {} of type 4 needs a 6×6 calibration matrix", p + 1)));
      // Stored (column, row, plate) with the first index fastest: output i = Σ_j CAL(j, i) · channel j.
      plate.calMatrix.resize(6, 6);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) plate.calMatrix(i, j) = cal[36 * p + 6 * i + j];
    }
    f.plates.push_back(plate);
  }
}

}  // namespace

int C3dFile::pointIndex(const std::string& label) const {
  for (std::size_t i = 0; i < pointLabels.size(); ++i)
    if (pointLabels[i] == label) return static_cast<int>(i);
  return -1;
}

int C3dFile::analogIndex(const std::string& label) const {
  for (std::size_t i = 0; i < analogLabels.size(); ++i)
    if (analogLabels[i] == label) return static_cast<int>(i);
  return -1;
}

C3dFile readC3d(const std::string& path) {
  const Bytes b(path, readAll(path));
  C3dFile f;
  f.source = path;
  b.require(0, kBlock, "the 512-byte header");
  if (b.u8(1) != 0x50)
    throw InputError(inputMessage(path, "byte 1", fmt::format("C3D key 0x50 expected, found 0x{:02x}: not a C3D file", b.u8(1))));

  // Header words (1-based in the documentation; byte offset = 2 · (word − 1)).
  f.parameterBlock = b.u8(0);
  const int headerPoints = b.u16(2);
  const int analogWords = b.u16(4);  // analog values per frame, all channels
  f.firstFrame = b.u16(6);
  f.lastFrame = b.u16(8);
  f.maxInterpolationGap = b.u16(10);
  f.dataStartBlock = b.u16(16);
  f.frameRate = b.f32(20);

  // Parameter section and processor type (byte 4 of its preamble; 84 Intel, 85 DEC, 86 MIPS).
  const std::size_t pstart = (static_cast<std::size_t>(f.parameterBlock) - 1) * kBlock;
  if (f.parameterBlock < 1) throw InputError(inputMessage(path, "byte 0", "parameter block pointer is 0"));
  b.require(pstart, 4, fmt::format("the parameter section (block {})", f.parameterBlock));
  f.processorType = b.u8(pstart + 3);
  if (f.processorType == 85 || f.processorType == 86)
    throw InputError(inputMessage(path, fmt::format("byte {}", pstart + 3),
                                  fmt::format("processor type {} ({}) is not supported: only Intel (84) C3D files are read; convert the file to Intel byte order",
                                              f.processorType, f.processorType == 85 ? "DEC" : "MIPS/SGI")));
  if (f.processorType != 84)
    throw InputError(inputMessage(path, fmt::format("byte {}", pstart + 3), fmt::format("processor type {} is not 84 (Intel), 85 (DEC) or 86 (MIPS)", f.processorType)));
  f.parameters = c3d_detail::readParameters(b, pstart);

  // The header's scale; POINT:SCALE where present (negative: float data).
  f.scale = scalar(f, "POINT", "SCALE", b.f32(12));
  f.floatData = f.scale < 0;
  f.pointRate = scalar(f, "POINT", "RATE", f.frameRate);
  if (f.frameRate <= 0) f.frameRate = f.pointRate;
  const int start = trialField(f.find("TRIAL", "ACTUAL_START_FIELD"));
  const int end = trialField(f.find("TRIAL", "ACTUAL_END_FIELD"));
  if (start > 0 && end >= start) f.firstFrame = start, f.lastFrame = end;
  const int frames = f.lastFrame - f.firstFrame + 1;
  if (frames < 0) throw InputError(inputMessage(path, "header words 4–5", fmt::format("last frame {} before first frame {}", f.lastFrame, f.firstFrame)));

  // Point labels and units.
  const int nPoints = integer(f, "POINT", "USED", headerPoints, -32768, 65535, true);
  if (nPoints != headerPoints)
    throw InputError(inputMessage(path, "POINT:USED", fmt::format("{} points but the header says {}", nPoints, headerPoints)));
  f.pointLabels = strings(f, "POINT", "LABELS");
  f.pointDescriptions = strings(f, "POINT", "DESCRIPTIONS");
  for (int i = static_cast<int>(f.pointLabels.size()); i < nPoints; ++i) f.pointLabels.push_back(fmt::format("uname*{}", i + 1));
  f.pointLabels.resize(nPoints);
  if (const C3dParameter* u = f.find("POINT", "UNITS"); u && u->type == -1 && !u->strings().empty()) f.pointUnits = u->strings()[0];

  // Analog channels: count, per-frame samples, scaling (raw − OFFSET) · SCALE · GEN_SCALE.
  const int nAnalog = integer(f, "ANALOG", "USED", 0, -32768, 65535, true);
  if (nAnalog > 0 && analogWords % nAnalog != 0)
    throw InputError(inputMessage(path, "ANALOG:USED", fmt::format("{} analog values per frame (header word 3) is not a multiple of {} channels", analogWords, nAnalog)));
  if (nAnalog == 0 && analogWords != 0)
    throw InputError(inputMessage(path, "ANALOG:USED", fmt::format("missing or 0, but the header has {} analog values per frame", analogWords)));
  f.analogPerFrame = nAnalog > 0 ? analogWords / nAnalog : 0;
  f.analogRate = scalar(f, "ANALOG", "RATE", f.pointRate * f.analogPerFrame);
  f.analogLabels = strings(f, "ANALOG", "LABELS");
  for (int i = static_cast<int>(f.analogLabels.size()); i < nAnalog; ++i) f.analogLabels.push_back(fmt::format("channel{}", i + 1));
  f.analogLabels.resize(nAnalog);
  f.analogUnits = strings(f, "ANALOG", "UNITS");
  f.analogUnits.resize(nAnalog);
  f.analogDescriptions = strings(f, "ANALOG", "DESCRIPTIONS");
  f.analogDescriptions.resize(nAnalog);
  auto scales = numbers(f, "ANALOG", "SCALE");
  auto offsets = numbers(f, "ANALOG", "OFFSET");
  scales.resize(nAnalog, 1.0);
  offsets.resize(nAnalog, 0.0);
  const double genScale = scalar(f, "ANALOG", "GEN_SCALE", 1.0);
  bool isUnsigned = false;
  if (const C3dParameter* fmtp = f.find("ANALOG", "FORMAT"); fmtp && fmtp->type == -1 && !fmtp->strings().empty())
    isUnsigned = fmtp->strings()[0] == "UNSIGNED";
  // Unsigned offsets are stored in int16 words: read them back as unsigned.
  if (isUnsigned)
    for (auto& o : offsets) if (o < 0) o += 65536;

  // Data section.
  if (f.dataStartBlock < 1) f.dataStartBlock = integer(f, "POINT", "DATA_START", 0, -32768, 65535, true);
  if (f.dataStartBlock < 1) throw InputError(inputMessage(path, "header word 9", "data start block is 0"));
  const std::size_t word = f.floatData ? 4 : 2;
  const std::size_t perFrame = (4 * static_cast<std::size_t>(nPoints) + static_cast<std::size_t>(analogWords)) * word;
  const std::size_t dstart = (static_cast<std::size_t>(f.dataStartBlock) - 1) * kBlock;
  b.require(dstart, perFrame * static_cast<std::size_t>(frames),
            fmt::format("the data section ({} frames of {} points and {} analog values, from block {})", frames, nPoints, analogWords, f.dataStartBlock));

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double pscale = std::abs(f.scale);
  f.points.resize(frames, 3 * nPoints);
  f.residuals.resize(frames, nPoints);
  f.cameraMasks.resize(frames, nPoints);
  f.analog.resize(static_cast<Eigen::Index>(frames) * f.analogPerFrame, nAnalog);
  for (int r = 0; r < frames; ++r) {
    const std::uint8_t* p = b.ptr(dstart + perFrame * r);
    auto value = [&](std::size_t k) -> double {
      return f.floatData ? static_cast<double>(c3d_detail::leFloat(p + 4 * k)) : static_cast<double>(static_cast<std::int16_t>(c3d_detail::le16(p + 2 * k)));
    };
    for (int i = 0; i < nPoints; ++i) {
      // Residual word: as an int16, negative = invalid; high byte cameras, low byte residual / |scale|.
      const double w = value(4 * i + 3);
      // Float data store the word's integer value as a float: anything else is a corrupt file.
      if (!(w >= -65536 && w <= 65536))
        throw InputError(inputMessage(path, fmt::format("byte {}", dstart + perFrame * r + word * (4 * i + 3)),
                                      fmt::format("frame {}, point {}: residual word {:g} is not a 16-bit value (corrupt data section?)",
                                                  f.firstFrame + r, f.pointLabels[i], w)));
      const int iw = static_cast<std::int16_t>(static_cast<int>(w) & 0xFFFF);
      const bool valid = iw >= 0;
      const double s = f.floatData ? 1.0 : pscale;
      for (int c = 0; c < 3; ++c) f.points(r, 3 * i + c) = valid ? value(4 * i + c) * s : nan;
      f.residuals(r, i) = valid ? (iw & 0xFF) * pscale : -1.0;
      f.cameraMasks(r, i) = valid ? static_cast<std::uint8_t>((iw >> 8) & 0xFF) : 0;
    }
    const std::size_t a0 = 4 * static_cast<std::size_t>(nPoints);
    for (int s = 0; s < f.analogPerFrame; ++s)
      for (int c = 0; c < nAnalog; ++c) {
        const std::size_t k = a0 + static_cast<std::size_t>(s) * nAnalog + c;
        double raw = value(k);
        if (isUnsigned && !f.floatData) raw = c3d_detail::le16(p + 2 * k);
        f.analog(static_cast<Eigen::Index>(r) * f.analogPerFrame + s, c) = (raw - offsets[c]) * scales[c] * genScale;
      }
  }

  readHeaderEvents(b, f);
  readEvents(f);
  readForcePlates(f);
  return f;
}

}  // namespace myoknee::io
