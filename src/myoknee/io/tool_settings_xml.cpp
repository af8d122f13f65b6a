#include "myoknee/io/tool_settings_xml.h"

#include "myoknee/error.h"

namespace myoknee::io::detail {

std::string ToolSettingsXml::note(pugi::xml_node element, const std::string& why) const {
  return inputMessage(xml.path, where(xml, element), why);
}

void openToolSettings(const std::string& path, std::initializer_list<const char*> tools, const char* expected, ToolSettingsXml& out) {
  loadXml(path, out.xml);
  out.folder = std::filesystem::path(path).parent_path();
  const pugi::xml_node root = out.xml.doc.document_element();
  for (const char* name : tools) {
    out.tool = std::string(root.name()) == name ? root : root.child(name);
    if (out.tool) return;
  }
  throw InputError(inputMessage(path, xmlPath(root), std::string("expected ") + expected));
}

}  // namespace myoknee::io::detail
