// Internal to the readers of OpenSim tool settings files (COMAKTool, JointMechanicsTool,
// InverseKinematicsTool / COMAKInverseKinematicsTool, ScaleTool): the one way such a file is
// opened, its tool element found and a setting that does not apply named. Not installed; only
// src/myoknee/io/*_settings.cpp include it (DESIGN habit 4: XML stays at the edges).
#pragma once

#include "myoknee/io/osim_xml.h"

#include <filesystem>
#include <initializer_list>
#include <string>

namespace myoknee::io::detail {

/// An opened tool settings file.
struct ToolSettingsXml {
  XmlFile xml;
  pugi::xml_node tool;           ///< the tool element
  std::filesystem::path folder;  ///< the file's folder, which its file names are relative to
  /// The note on a setting read but not applied: "<file>: <element path> (line N): <why>".
  std::string note(pugi::xml_node element, const std::string& why) const;
};

/// Opens `path` (detail::loadXml) and finds its tool element: the root element or a child of the
/// root (OpenSim's <OpenSimDocument>) named one of `tools` (the first name found wins). Throws
/// InputError naming the file and its root element, "expected <expected>", when there is none.
void openToolSettings(const std::string& path, std::initializer_list<const char*> tools, const char* expected,
                      ToolSettingsXml& out);

}  // namespace myoknee::io::detail
