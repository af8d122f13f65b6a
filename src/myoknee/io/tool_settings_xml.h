// Internal to the readers of OpenSim tool settings files (COMAKTool, JointMechanicsTool,
// InverseKinematicsTool / COMAKInverseKinematicsTool, ScaleTool): the one way such a file is
// opened, its tool element found, a file name in it resolved and a setting that does not apply
// named. Not installed; only src/myoknee/io/*_settings.cpp include it (DESIGN habit 4: XML stays
// at the edges).
#pragma once

#include "myoknee/io/osim_xml.h"

#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

namespace myoknee::io::detail {

/// An opened tool settings file.
class ToolSettingsXml {
 public:
  /// Opens `path` (detail::loadXml) and finds its tool element: the root element or a child of
  /// the root (OpenSim's <OpenSimDocument>) named one of `tools` (the first name found wins).
  /// Notes go to `notes`. Throws InputError naming the file and its root element, "expected
  /// <expected>", when there is none.
  ToolSettingsXml(const std::string& path, std::initializer_list<const char*> tools, const char* expected,
                  std::vector<std::string>& notes);
  ToolSettingsXml(const ToolSettingsXml&) = delete;
  ToolSettingsXml& operator=(const ToolSettingsXml&) = delete;

  XmlFile xml;
  pugi::xml_node tool;  ///< the tool element

  /// A file name of the settings resolved against the file's folder (detail::resolvePath).
  std::string resolve(const std::string& file) const;
  /// Names a setting read but not applied: appends "<file>: <element path> (line N): <why>".
  void note(pugi::xml_node element, const std::string& why);

 private:
  std::filesystem::path folder_;
  std::vector<std::string>& notes_;
};

}  // namespace myoknee::io::detail
