// C3D motion-capture files (c3d.org): header, parameter section, 3D points, analog channels,
// events and force-platform descriptions. Intel byte order (processor type 84), float and
// scaled-integer data. Force-plate loads are in c3d_force_plates.h, exports in c3d_export.h.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace myoknee::io {

/// One parameter of the parameter section. Values are kept as stored (little-endian bytes) and
/// decoded on request. `dims` follow the file's (Fortran) order: the first index varies fastest;
/// for a character parameter dims[0] is the length of each string.
struct C3dParameter {
  std::string group, name, description;
  int type = 0;                 ///< -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;        ///< empty for a scalar
  std::vector<std::uint8_t> bytes;
  bool locked = false;
  std::size_t offset = 0;       ///< byte offset of the parameter's record in the file (for messages)

  /// Number of values (the product of dims, 1 for a scalar; for char, the number of characters).
  std::size_t count() const;
  /// Value i as a number (byte unsigned, int16 signed, float). Throws InputError if char.
  double number(std::size_t i) const;
  std::vector<double> numbers() const;
  /// Strings of a char parameter: each of dims[0] characters, trailing blanks removed.
  std::vector<std::string> strings() const;
};

/// An event: from the EVENT group (times, labels, contexts) or from the header's event section.
struct C3dEvent {
  std::string label, context, description;
  double time = 0;              ///< s from the start of the trial, as stored
  bool fromHeader = false;
};

/// A force platform as the FORCE_PLATFORM group describes it (distances in POINT:UNITS).
struct C3dForcePlate {
  int type = 0;                         ///< 1–4
  std::vector<int> channels;            ///< 0-based analog channel indices (6 or 8)
  Eigen::Matrix<double, 3, 4> corners;  ///< columns: corners 1–4 in the lab frame
  Eigen::Vector3d origin;               ///< ORIGIN, in plate coordinates
  Eigen::MatrixXd calMatrix;            ///< type 4 only: outputs × channels (6 × 6)
};

/// The content of a .c3d file.
struct C3dFile {
  std::string source;
  // header
  int processorType = 84;
  int parameterBlock = 0, dataStartBlock = 0;
  int firstFrame = 0, lastFrame = 0;   ///< 1-based c3d frame numbers (TRIAL fields where present)
  int maxInterpolationGap = 0;
  double scale = 0;                    ///< point scale; negative means float data
  double frameRate = 0;                ///< header frame rate (Hz)
  bool floatData = false;
  int analogPerFrame = 0;              ///< analog samples per frame per channel
  std::vector<C3dParameter> parameters;

  // points: frames × (3 · labels), in pointUnits; NaN where the residual word is negative
  std::vector<std::string> pointLabels, pointDescriptions;
  std::string pointUnits;
  double pointRate = 0;
  Eigen::MatrixXd points;
  Eigen::MatrixXd residuals;           ///< frames × labels (POINT:UNITS); -1 for invalid
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> cameraMasks;

  // analog: (frames · analogPerFrame) × channels, (raw − OFFSET) · SCALE · GEN_SCALE
  std::vector<std::string> analogLabels, analogUnits, analogDescriptions;
  double analogRate = 0;
  Eigen::MatrixXd analog;

  std::vector<C3dEvent> events;
  std::vector<C3dForcePlate> plates;

  int numFrames() const { return static_cast<int>(points.rows()); }
  /// The parameter group:name (case-insensitive), or nullptr.
  const C3dParameter* find(const std::string& group, const std::string& name) const;
  int pointIndex(const std::string& label) const;   ///< index or -1
  int analogIndex(const std::string& label) const;  ///< index or -1
};

/// Reads a .c3d. Throws InputError naming the file and the byte offset or parameter for a
/// truncated file or parameter section, a pointer beyond the end of the file, a processor type
/// other than Intel (84), inconsistent sizes, or force-plate parameters that do not fit.
C3dFile readC3d(const std::string& path);

namespace c3d_detail {

/// Bounds-checked little-endian reads from a whole file in memory; errors name the byte offset.
class Bytes {
 public:
  Bytes(std::string file, std::vector<std::uint8_t> data) : file_(std::move(file)), data_(std::move(data)) {}
  std::size_t size() const { return data_.size(); }
  const std::string& file() const { return file_; }
  void require(std::size_t offset, std::size_t n, const std::string& what) const;
  std::uint8_t u8(std::size_t at) const { require(at, 1, "a byte"); return data_[at]; }
  std::int8_t i8(std::size_t at) const { return static_cast<std::int8_t>(u8(at)); }
  std::uint16_t u16(std::size_t at) const;
  std::int16_t i16(std::size_t at) const { return static_cast<std::int16_t>(u16(at)); }
  float f32(std::size_t at) const;
  const std::uint8_t* ptr(std::size_t at) const { return data_.data() + at; }

 private:
  std::string file_;
  std::vector<std::uint8_t> data_;
};

/// Decodes little-endian values without bounds checks (callers checked the range).
inline std::uint16_t le16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
float leFloat(const std::uint8_t* p);

/// Reads the parameter section starting at byte `start` (its 4-byte preamble included).
std::vector<C3dParameter> readParameters(const Bytes& b, std::size_t start);

}  // namespace c3d_detail

}  // namespace myoknee::io
