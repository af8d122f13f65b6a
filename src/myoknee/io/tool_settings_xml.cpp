#include "myoknee/io/tool_settings_xml.h"

#include "myoknee/error.h"

namespace myoknee::io::detail {

ToolSettingsXml::ToolSettingsXml(const std::string& path, std::initializer_list<const char*> tools, const char* expected,
                                 std::vector<std::string>& notes)
    : folder_(std::filesystem::path(path).parent_path()), notes_(notes) {
  loadXml(path, xml);
  const pugi::xml_node root = xml.doc.document_element();
  for (const char* name : tools) {
    tool = std::string(root.name()) == name ? root : root.child(name);
    if (tool) return;
  }
  throw InputError(inputMessage(path, xmlPath(root), std::string("expected ") + expected));
}

std::string ToolSettingsXml::resolve(const std::string& file) const { return resolvePath(folder_, file); }

void ToolSettingsXml::note(pugi::xml_node element, const std::string& why) {
  notes_.push_back(inputMessage(xml.path, where(xml, element), why));
}

}  // namespace myoknee::io::detail
