// Internal to the .osim reader: loading XML with line-aware errors, reading OpenSim property
// values (numbers, vectors, booleans, word lists) and OpenSim Function elements. Not installed;
// only src/myoknee/io/osim*.cpp include it (DESIGN habit 4: XML stays at the edges).
#pragma once

#include "myoknee/model/spec.h"

#include <pugixml.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace myoknee {
struct IKTaskSet;  // ik_tasks.h (io::IKTaskSet is a using-alias of it, io/ik_settings.h)
}

namespace myoknee::io::detail {

/// A parsed XML file together with what is needed to name lines in error messages.
struct XmlFile {
  std::string path;
  std::string text;
  std::vector<std::size_t> lineStarts;  ///< byte offset of the start of each line
  pugi::xml_document doc;

  /// 1-based line of a byte offset into `text` (0 when unknown).
  int lineOf(std::ptrdiff_t offset) const;
};

/// The deepest element nesting any XML file may have: OpenSim models nest about 15 deep; a
/// subject file 10,000 deep, copied into an output with its indentation, grew to 51 GB.
inline constexpr int kMaxXmlDepth = 100;

/// Parses `bytes` (the content of `path`) into `doc` with pugixml `options`: every XML reader's
/// parse. Throws InputError naming the file and line when it is not well-formed XML, holds no
/// element, or nests elements more than kMaxXmlDepth deep.
void parseXml(const std::string& path, const std::string& bytes, pugi::xml_document& doc, unsigned options = pugi::parse_default);

/// Reads and parses `path` into `out`. Throws InputError when the file is missing or
/// unreadable, or is not well-formed XML (with the line of the parse error).
void loadXml(const std::string& path, XmlFile& out);

/// Writes `doc` to `path` atomically (io/atomic_file.h): the writer's comment (version.h) and `note`,
/// when given, as comments before the root element `root`; `indent` per level. Throws InputError when
/// the file cannot be written.
void saveXml(pugi::xml_document& doc, pugi::xml_node root, const std::string& path, const char* indent, const std::string& note = "");

/// Rewrites an OpenSim 3.x model document (its <OpenSimDocument> root) in OpenSim 4's layout,
/// Version 40000 (osim_convert.cpp says element by element what changes); a 4.x document is left
/// as it is. Throws InputError naming `file` for a joint without a parent body.
void convertToOpenSim4(const std::string& file, pugi::xml_node root);

/// XPath-like location of an element, with [@name='...'] on named elements, e.g.
/// /OpenSimDocument/Model/JointSet/objects/CustomJoint[@name='knee_r'].
std::string xmlPath(pugi::xml_node node);

/// "xml path (line N)" for error messages.
std::string where(const XmlFile& f, pugi::xml_node node);

/// Throws InputError naming the file, the element (path and line) and `what`.
[[noreturn]] void fail(const XmlFile& f, pugi::xml_node node, const std::string& what);

/// The element's text with surrounding white space removed.
std::string text(pugi::xml_node node);

/// The element's text as one file or folder name part (a results_prefix; io/path_names.h); fails
/// naming the element when it is a path, "..", holds a separator or control character ("" when empty).
std::string fileNameText(const XmlFile& f, pugi::xml_node node);

/// The trimmed text of the child element `name`, or "" when absent.
std::string childText(pugi::xml_node node, const char* name);

/// The `name` attribute of an element.
std::string nameOf(pugi::xml_node node);

/// The numbers of an element's text (white-space separated; Inf, -Inf and NaN accepted).
std::vector<double> numbers(const XmlFile& f, pugi::xml_node node);

/// Child `name` as one number, or `fallback` when the child is absent or empty.
double childNumber(const XmlFile& f, pugi::xml_node node, const char* name, double fallback);

/// `v`, read from `node`, as an int: a value that is not a whole number in int's range fails naming
/// the node (a cast of 1e300 to int is undefined behaviour).
int wholeNumber(const XmlFile& f, pugi::xml_node node, double v);

/// Child `name` as three numbers, or `fallback` when absent or empty.
model::Vec3 childVec3(const XmlFile& f, pugi::xml_node node, const char* name, const model::Vec3& fallback);

/// A file property's text: "" when empty or OpenSim's "Unassigned".
std::string fileText(pugi::xml_node node);

/// A file name resolved relative to `dir` (absolute names normalised, "" unchanged).
std::string resolvePath(const std::filesystem::path& dir, const std::string& file);

/// The element's text as exactly one number; fails naming the element otherwise.
double oneNumber(const XmlFile& f, pugi::xml_node node);

/// The element's text as a boolean (true/false, case-insensitive, or a number: non-zero is true).
bool boolValue(const XmlFile& f, pugi::xml_node node);

/// Child `name` as a boolean ("true"/"false", case-insensitive; 1/0), or `fallback` when absent.
bool childBool(const XmlFile& f, pugi::xml_node node, const char* name, bool fallback);

/// Child `name` as white-space separated words.
std::vector<std::string> childWords(pugi::xml_node node, const char* name);

/// Parses a scalar property text (a number or a boolean); false when it is neither.
bool parseScalar(const std::string& s, double& value);

/// True for the Function element types the reader supports.
bool isFunctionType(const std::string& type);

/// The Function element of `owner`'s function property `property`, in either layout:
/// OpenSim 4 (<LinearFunction name="function">) or OpenSim 3 (<function><LinearFunction>).
/// Returns an empty node when the property is absent or empty.
pugi::xml_node findFunction(pugi::xml_node owner, const char* property);

/// Parses a Function element (Constant, LinearFunction, SimmSpline, PiecewiseLinearFunction,
/// PolynomialFunction, GCVSpline, MultiplierFunction). Throws InputError for any other type or
/// for malformed knots.
model::FunctionSpec parseFunction(const XmlFile& f, pugi::xml_node element);

/// The last component of an OpenSim component path ("/jointset/knee_r/knee_flex_r" -> "knee_flex_r").
std::string lastPathComponent(const std::string& path);

/// Joins a relative OpenSim socket path to the path of the component that owns the socket and
/// removes "." and ".." components; absolute paths are only normalised.
std::string absoluteComponentPath(const std::string& ownerPath, const std::string& ref);

/// Looks a mesh file up as OpenSim does: as written when absolute, else beside the model, then
/// in <model dir>/Geometry. Returns the path found, or "" when none exists.
std::string findMesh(const std::filesystem::path& modelDir, const std::string& file);

/// The tasks of an <IKTaskSet> element, inline or in the file its `file` attribute names
/// (ik_settings.cpp; shared by the IK and ScaleTool setup readers).
IKTaskSet readIKTaskSetElement(const XmlFile& f, pugi::xml_node set);

}  // namespace myoknee::io::detail
