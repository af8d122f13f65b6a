// Reading OpenSim ExternalLoads files (OpenSim 3 and 4 formats) and checking their data columns.
#include "myoknee/io/external_loads.h"

#include "myoknee/error.h"
#include "myoknee/io/osim_xml.h"
#include "myoknee/io/text_scan.h"

#include <pugixml.hpp>

#include <cctype>
#include <filesystem>

namespace myoknee::io {
namespace {

namespace fs = std::filesystem;

// Text of a child element with surrounding white space removed; "Unassigned" (OpenSim 3's
// placeholder for an unset string) reads as empty.
std::string childText(const pugi::xml_node& node, const char* name) {
  std::string s = node.child(name).text().get();
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  s = s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
  if (s == "Unassigned") return {};
  return s;
}

bool isTrue(const std::string& s) { return s == "true" || s == "1"; }

// The last component of a path written with either '/' or '\' separators.
std::string fileNameOf(const std::string& written) {
  const auto slash = written.find_last_of("/\\");
  return slash == std::string::npos ? written : written.substr(slash + 1);
}

// The first <ExternalLoads> element: the document root, a child of <OpenSimDocument>, or nested
// deeper (e.g. inside a tool's setup).
pugi::xml_node findExternalLoads(const pugi::xml_document& doc) {
  for (pugi::xml_node n = doc.first_child(); n; n = n.next_sibling())
    if (std::string(n.name()) == "ExternalLoads") return n;
  return doc.select_node("//ExternalLoads").node();
}

// Columns of `identifier`'s x, y, z components in `table`, or an empty optional.
std::optional<std::array<int, 3>> findColumns(const Table& table, const std::string& identifier) {
  for (const char* sep : {"", "_"}) {
    std::array<int, 3> c{};
    const char* axes = "xyz";
    bool all = true;
    for (int k = 0; k < 3; ++k) {
      c[k] = table.column(identifier + sep + axes[k]);
      all = all && c[k] >= 0;
    }
    if (all) return c;
  }
  // OpenSim's rule: exactly three columns whose labels start with the identifier, in file order.
  std::array<int, 3> c{};
  int found = 0;
  for (std::size_t i = 0; i < table.labels.size(); ++i) {
    if (table.labels[i].compare(0, identifier.size(), identifier) != 0) continue;
    if (found == 3) return std::nullopt;
    c[found++] = static_cast<int>(i);
  }
  if (found == 3) return c;
  return std::nullopt;
}

// Resolves one identifier of one ExternalForce or throws naming the xml, force and column.
std::array<int, 3> requireColumns(const ExternalLoads& loads, const ExternalForceSpec& force,
                                  const char* element, const std::string& identifier) {
  if (auto c = findColumns(loads.data, identifier)) return *c;
  std::string missing;
  for (const char* axis : {"x", "y", "z"})
    if (loads.data.column(identifier + axis) < 0) { missing = identifier + axis; break; }
  throw InputError(inputMessage(
      loads.file, "ExternalForce \"" + force.name + "\" <" + element + ">",
      "data file " + loads.dataFile + " has no column \"" + missing + "\" (expected columns " +
          identifier + "x, " + identifier + "y, " + identifier + "z, or " + identifier + "_x, _y, _z)"));
}

// Finds the data file that <datafile> names: as written (relative to the .xml), else the same
// file name beside the .xml, with a warning.
std::string resolveDataFile(const std::string& xml, const std::string& written, std::vector<std::string>& warnings) {
  const fs::path dir = fs::path(xml).parent_path();
  const fs::path asWritten = fs::path(written).is_absolute() ? fs::path(written) : dir / written;
  std::error_code ec;
  if (fs::is_regular_file(asWritten, ec)) return asWritten.lexically_normal().string();
  const fs::path beside = dir / fileNameOf(written);
  if (fs::is_regular_file(beside, ec)) {
    warnings.push_back(inputMessage(xml, "<datafile>", "\"" + written + "\" not found; using " +
                                                            beside.lexically_normal().string() + " beside the xml"));
    return beside.lexically_normal().string();
  }
  throw InputError(inputMessage(xml, "<datafile>", "data file \"" + written + "\" not found (also tried " +
                                                       beside.lexically_normal().string() + ")"));
}

}  // namespace

ExternalLoads readExternalLoads(const std::string& path, const std::optional<std::string>& dataFileOverride) {
  ExternalLoads loads;
  loads.file = path;

  // Parse the document and find the ExternalLoads element.
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(inputMessage(path, "", "file not found"));
  pugi::xml_document doc;
  const std::string bytes = text::readFile(path);
  detail::parseXml(path, bytes, doc);
  const pugi::xml_node root = findExternalLoads(doc);
  if (!root) throw InputError(inputMessage(path, "", "expected an <ExternalLoads> element"));
  loads.name = root.attribute("name").as_string();
  if (const pugi::xml_node osd = doc.child("OpenSimDocument")) loads.version = osd.attribute("Version").as_int();

  // The ExternalForce objects (both formats keep them in <objects>; accept them directly too).
  const pugi::xml_node objects = root.child("objects") ? root.child("objects") : root;
  for (const pugi::xml_node f : objects.children("ExternalForce")) {
    ExternalForceSpec s;
    s.name = f.attribute("name").as_string();
    s.appliedToBody = childText(f, "applied_to_body");
    if (s.appliedToBody.empty()) s.appliedToBody = childText(f, "body");  // OpenSim 2 name
    if (auto v = childText(f, "force_expressed_in_body"); !v.empty()) s.forceExpressedIn = v;
    if (auto v = childText(f, "point_expressed_in_body"); !v.empty()) s.pointExpressedIn = v;
    s.forceIdentifier = childText(f, "force_identifier");
    s.pointIdentifier = childText(f, "point_identifier");
    s.torqueIdentifier = childText(f, "torque_identifier");
    s.dataSourceName = childText(f, "data_source_name");
    if (f.child("appliesForce")) s.enabled = isTrue(childText(f, "appliesForce"));  // OpenSim 4
    if (f.child("isDisabled")) s.enabled = !isTrue(childText(f, "isDisabled"));     // OpenSim 3
    const std::string where = "ExternalForce \"" + s.name + "\"";
    if (s.appliedToBody.empty())
      throw InputError(inputMessage(path, where + " <applied_to_body>", "expected the name of a body"));
    if (s.forceIdentifier.empty() && s.torqueIdentifier.empty())
      throw InputError(inputMessage(path, where, "expected a <force_identifier> or a <torque_identifier>"));
    if (s.forceIdentifier.empty() && s.hasPoint())
      throw InputError(inputMessage(path, where + " <point_identifier>", "a point is given but no force"));
    loads.forces.push_back(std::move(s));
  }

  // The other properties.
  loads.kinematicsFile = root.child("external_loads_model_kinematics_file").text().get();
  {
    const std::string cutoff = childText(root, "lowpass_cutoff_frequency_for_load_kinematics");
    if (!cutoff.empty()) {
      char* end = nullptr;
      loads.lowpassCutoffForLoadKinematics = std::strtod(cutoff.c_str(), &end);
      if (*end != '\0')
        throw InputError(inputMessage(path, "<lowpass_cutoff_frequency_for_load_kinematics>",
                                      "expected a number, found \"" + cutoff + "\""));
    }
  }

  // The data file: the override, else <datafile> resolved beside the xml.
  if (dataFileOverride) {
    if (!fs::is_regular_file(*dataFileOverride, ec))
      throw InputError(inputMessage(*dataFileOverride, "", "force data file (--grf) not found"));
    loads.dataFile = *dataFileOverride;
  } else {
    const std::string written = childText(root, "datafile");
    if (written.empty())
      throw InputError(inputMessage(path, "<datafile>",
                                    root.child("datafile") ? "is empty; expected the force data file (.mot/.sto)"
                                                           : "is missing; expected the force data file (.mot/.sto)"));
    loads.dataFile = resolveDataFile(path, written, loads.warnings);
  }
  loads.data = readSto(loads.dataFile);
  resolveExternalForceColumns(loads);
  return loads;
}

void resolveExternalForceColumns(ExternalLoads& loads) {
  // Every enabled force's identifiers must name three columns.
  for (ExternalForceSpec& s : loads.forces) {
    if (!s.enabled) continue;
    if (!s.forceIdentifier.empty()) s.forceColumns = requireColumns(loads, s, "force_identifier", s.forceIdentifier);
    if (s.hasPoint()) s.pointColumns = requireColumns(loads, s, "point_identifier", s.pointIdentifier);
    if (s.hasTorque()) s.torqueColumns = requireColumns(loads, s, "torque_identifier", s.torqueIdentifier);
  }
}

}  // namespace myoknee::io

namespace myoknee::io {

void writeExternalLoads(const ExternalLoads& loads, const std::string& path, const std::string& dataFileName) {
  pugi::xml_document doc;
  auto decl = doc.append_child(pugi::node_declaration);
  decl.append_attribute("version") = "1.0";
  decl.append_attribute("encoding") = "UTF-8";
  auto root = doc.append_child("OpenSimDocument");
  root.append_attribute("Version") = "40000";
  auto el = root.append_child("ExternalLoads");
  el.append_attribute("name") = loads.name.empty() ? "externalloads" : loads.name.c_str();
  auto objects = el.append_child("objects");
  auto text = [](pugi::xml_node parent, const char* name, const std::string& value) {
    parent.append_child(name).text().set(value.c_str());
  };
  for (const auto& f : loads.forces) {
    auto x = objects.append_child("ExternalForce");
    x.append_attribute("name") = f.name.c_str();
    text(x, "appliesForce", f.enabled ? "true" : "false");
    text(x, "applied_to_body", f.appliedToBody);
    text(x, "force_expressed_in_body", f.forceExpressedIn);
    text(x, "point_expressed_in_body", f.pointExpressedIn);
    text(x, "force_identifier", f.forceIdentifier);
    text(x, "point_identifier", f.pointIdentifier);
    text(x, "torque_identifier", f.torqueIdentifier);
    if (!f.dataSourceName.empty()) text(x, "data_source_name", f.dataSourceName);
  }
  el.append_child("groups");
  text(el, "datafile", dataFileName);
  if (!loads.kinematicsFile.empty()) text(el, "external_loads_model_kinematics_file", loads.kinematicsFile);
  if (loads.lowpassCutoffForLoadKinematics >= 0)
    text(el, "lowpass_cutoff_frequency_for_load_kinematics", std::to_string(loads.lowpassCutoffForLoadKinematics));
  detail::saveXml(doc, root, path, "\t");
}

}  // namespace myoknee::io
