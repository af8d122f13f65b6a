// XML loading and OpenSim property values for the .osim reader (see osim_xml.h).
#include "myoknee/io/osim_xml.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"
#include "myoknee/io/path_names.h"
#include "myoknee/io/text_scan.h"
#include "myoknee/version.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace myoknee::io::detail {

namespace fs = std::filesystem;

int XmlFile::lineOf(std::ptrdiff_t offset) const {
  if (offset < 0 || lineStarts.empty()) return 0;
  auto it = std::upper_bound(lineStarts.begin(), lineStarts.end(), static_cast<std::size_t>(offset));
  return static_cast<int>(it - lineStarts.begin());
}

void saveXml(pugi::xml_document& doc, pugi::xml_node root, const std::string& path, const char* indent, const std::string& note) {
  // A document read from an earlier output keeps one writer's comment: this one.
  for (pugi::xml_node c = doc.first_child(); c;) {
    const pugi::xml_node next = c.next_sibling();
    if (c.type() == pugi::node_comment && std::string(c.value()).rfind(" written by myoknee", 0) == 0) doc.remove_child(c);
    c = next;
  }
  doc.insert_child_before(pugi::node_comment, root).set_value((" written by " + writtenBy() + " ").c_str());
  if (!note.empty()) {
    std::string text = " " + note + " ";
    for (std::size_t p; (p = text.find("--")) != std::string::npos;) text.replace(p, 2, "- -");  // not allowed in a comment
    doc.insert_child_before(pugi::node_comment, root).set_value(text.c_str());
  }
  AtomicFile out(path);
  doc.save(out.stream(), indent, pugi::format_default);
  if (!out.stream()) throw InputError(inputMessage(path, "", "cannot write the file"));
  out.commit();
}

void loadXml(const std::string& path, XmlFile& out) {
  out.path = path;
  // Read the whole file first so that parse errors can be reported by line.
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(inputMessage(path, "", "file not found"));
  if (fs::is_directory(path, ec)) throw InputError(inputMessage(path, "", "is a directory, expected an XML file"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(inputMessage(path, "", "cannot open the file for reading"));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  out.text = buffer.str();

  out.lineStarts.assign(1, 0);
  for (std::size_t i = 0; i < out.text.size(); ++i)
    if (out.text[i] == '\n') out.lineStarts.push_back(i + 1);

  parseXml(path, out.text, out.doc);
}

void parseXml(const std::string& path, const std::string& bytes, pugi::xml_document& doc, unsigned options) {
  const pugi::xml_parse_result r = doc.load_buffer(bytes.data(), bytes.size(), options, pugi::encoding_auto);
  if (!r)
    throw InputError(inputMessage(path, text::lineRef(text::lineAtOffset(bytes, r.offset)), std::string("not well-formed XML: ") + r.description()));
  if (!doc.document_element()) throw InputError(inputMessage(path, "", "no XML element found (empty file?)"));
  // Depth first without recursion (a deep file must not exhaust the stack either); level 1: the root.
  int level = 1;
  pugi::xml_node n = doc.first_child();
  while (n) {
    if (n.type() == pugi::node_element && level > kMaxXmlDepth)
      throw InputError(inputMessage(path, text::lineRef(text::lineAtOffset(bytes, n.offset_debug())),
                                    "elements nested more than " + std::to_string(kMaxXmlDepth) + " deep (no model or settings file nests so deep)"));
    if (n.first_child()) {
      n = n.first_child();
      ++level;
      continue;
    }
    while (n && !n.next_sibling()) {
      n = n.parent();
      --level;
      if (n == doc) n = pugi::xml_node();
    }
    if (n) n = n.next_sibling();
  }
}

std::string xmlPath(pugi::xml_node node) {
  std::vector<std::string> parts;
  for (pugi::xml_node n = node; n && n.type() == pugi::node_element; n = n.parent()) {
    std::string part = n.name();
    // The model and the sets are unique in their parent: name only the objects.
    const bool unique = part == "Model" || (part.size() > 3 && part.compare(part.size() - 3, 3, "Set") == 0);
    if (const auto a = n.attribute("name"); a && !unique) {
      std::string name;  // control bytes (a tab or line end in a name) written out, so the message stays one line
      for (const char* c = a.value(); *c; ++c)
        name += static_cast<unsigned char>(*c) < 0x20 || *c == 0x7f ? text::printable(std::string_view(c, 1)) : std::string(1, *c);
      part += "[@name='" + name + "']";
    }
    parts.push_back(std::move(part));
  }
  std::string p;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) p += "/" + *it;
  return p;
}

std::string where(const XmlFile& f, pugi::xml_node node) {
  std::string w = xmlPath(node);
  if (const int line = f.lineOf(node.offset_debug()); line > 0) w += " (line " + std::to_string(line) + ")";
  return w;
}

void fail(const XmlFile& f, pugi::xml_node node, const std::string& what) {
  throw InputError(inputMessage(f.path, where(f, node), what));
}

static std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string text(pugi::xml_node node) { return trim(node.child_value()); }

std::string fileNameText(const XmlFile& f, pugi::xml_node node) {
  const std::string t = text(node);
  if (const std::string m = t.empty() ? std::string() : pathNameMessage(t, std::string("<") + node.name() + ">"); !m.empty()) fail(f, node, m);
  return t;
}

std::string childText(pugi::xml_node node, const char* name) {
  const pugi::xml_node c = node.child(name);
  return c ? text(c) : std::string();
}

std::string nameOf(pugi::xml_node node) { return node.attribute("name").value(); }

// One number; accepts what OpenSim writes (including Inf, -Inf, NaN).
static bool parseDouble(const std::string& word, double& v) {
  if (word.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(word.c_str(), &end);
  return end == word.c_str() + word.size();
}

std::vector<double> numbers(const XmlFile& f, pugi::xml_node node) {
  std::vector<double> out;
  std::istringstream words(node.child_value());
  std::string w;
  while (words >> w) {
    double v = 0;
    if (!parseDouble(w, v)) fail(f, node, "expected numbers, found '" + w + "'");
    out.push_back(v);
  }
  return out;
}

double childNumber(const XmlFile& f, pugi::xml_node node, const char* name, double fallback) {
  const pugi::xml_node c = node.child(name);
  if (!c) return fallback;
  const auto v = numbers(f, c);
  if (v.empty()) return fallback;
  if (v.size() != 1) fail(f, c, "expected one number, found " + std::to_string(v.size()));
  return v[0];
}

int wholeNumber(const XmlFile& f, pugi::xml_node node, double v) {
  if (!(v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max() && std::floor(v) == v))
    fail(f, node, "expected a whole number, found " + text(node));
  return static_cast<int>(v);
}

model::Vec3 childVec3(const XmlFile& f, pugi::xml_node node, const char* name, const model::Vec3& fallback) {
  const pugi::xml_node c = node.child(name);
  if (!c) return fallback;
  const auto v = numbers(f, c);
  if (v.empty()) return fallback;
  if (v.size() != 3) fail(f, c, "expected 3 numbers, found " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

static std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::string fileText(pugi::xml_node node) {
  const std::string s = text(node);
  return s == "Unassigned" ? std::string() : s;
}

std::string resolvePath(const std::filesystem::path& dir, const std::string& file) {
  if (file.empty()) return file;
  const std::filesystem::path p(file);
  return (p.is_absolute() ? p : dir / p).lexically_normal().string();
}

double oneNumber(const XmlFile& f, pugi::xml_node node) {
  const std::vector<double> v = numbers(f, node);
  if (v.size() != 1) fail(f, node, "expected one number, found '" + text(node) + "'");
  return v[0];
}

bool boolValue(const XmlFile& f, pugi::xml_node node) {
  double v = 0;
  if (!parseScalar(text(node), v)) fail(f, node, "expected true or false, found '" + text(node) + "'");
  return v != 0;
}

bool childBool(const XmlFile& f, pugi::xml_node node, const char* name, bool fallback) {
  const pugi::xml_node c = node.child(name);
  if (!c) return fallback;
  const std::string s = lower(text(c));
  if (s.empty()) return fallback;
  if (s == "true" || s == "1") return true;
  if (s == "false" || s == "0") return false;
  fail(f, c, "expected true or false, found '" + s + "'");
}

std::vector<std::string> childWords(pugi::xml_node node, const char* name) {
  std::vector<std::string> out;
  std::istringstream words(node.child(name).child_value());
  std::string w;
  while (words >> w) out.push_back(w);
  return out;
}

bool parseScalar(const std::string& s, double& value) {
  const std::string t = trim(s);
  if (parseDouble(t, value)) return true;
  const std::string l = lower(t);
  if (l == "true") { value = 1.0; return true; }
  if (l == "false") { value = 0.0; return true; }
  return false;
}

std::string lastPathComponent(const std::string& path) {
  std::string p = trim(path);
  while (!p.empty() && p.back() == '/') p.pop_back();
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

std::string absoluteComponentPath(const std::string& ownerPath, const std::string& ref) {
  const std::string r = trim(ref);
  const std::string joined = (!r.empty() && r.front() == '/') ? r : ownerPath + "/" + r;
  // Normalise component by component.
  std::vector<std::string> parts;
  std::istringstream in(joined);
  std::string part;
  while (std::getline(in, part, '/')) {
    if (part.empty() || part == ".") continue;
    if (part == "..") {
      if (!parts.empty()) parts.pop_back();
      continue;
    }
    parts.push_back(part);
  }
  std::string out;
  for (const auto& p : parts) out += "/" + p;
  return out.empty() ? "/" : out;
}

std::string findMesh(const fs::path& modelDir, const std::string& file) {
  const std::string name = trim(file);
  if (name.empty()) return {};
  std::error_code ec;
  const fs::path p(name);
  if (p.is_absolute()) return fs::is_regular_file(p, ec) ? p.string() : std::string();
  for (const fs::path& candidate : {modelDir / p, modelDir / "Geometry" / p})
    if (fs::is_regular_file(candidate, ec)) return candidate.lexically_normal().string();
  return {};
}

}  // namespace myoknee::io::detail
