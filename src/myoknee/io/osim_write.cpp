// Writing .osim documents: the model's own XML with some values replaced (osim.h).
#include "myoknee/io/osim.h"

#include "myoknee/error.h"
#include "myoknee/io/atomic_file.h"

#include <pugixml.hpp>

#include <cstdio>

namespace myoknee::io {

void writeOsimWithMuscleValues(const std::string& inputOsim, const std::vector<OsimMuscleValues>& muscles,
                               const std::string& note, const std::string& outputPath) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(inputOsim.c_str(), pugi::parse_default | pugi::parse_comments | pugi::parse_declaration);
  if (!parsed) throw InputError(inputMessage(inputOsim, "", std::string("a readable .osim document (") + parsed.description() + ")"));
  const pugi::xml_node root = doc.child("OpenSimDocument");
  if (!root) throw InputError(inputMessage(inputOsim, "", "an <OpenSimDocument> root element"));
  for (const auto& m : muscles) {
    const pugi::xml_node node = root.find_node([&](pugi::xml_node n) {
      return n.type() == pugi::node_element && m.name == n.attribute("name").value() && n.child("max_isometric_force");
    });
    if (!node) throw InputError(inputMessage(inputOsim, "ForceSet", "a muscle named '" + m.name + "' with <max_isometric_force>"));
    const std::pair<const char*, double> values[] = {{"max_isometric_force", m.maxIsometricForce},
                                                     {"optimal_fiber_length", m.optimalFiberLength},
                                                     {"tendon_slack_length", m.tendonSlackLength}};
    for (const auto& [element, v] : values) {
      pugi::xml_node e = node.child(element);
      if (!e) throw InputError(inputMessage(inputOsim, "muscle " + m.name, std::string("a <") + element + "> element"));
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      e.text().set(buf);
    }
  }
  if (!note.empty()) {
    std::string text = " " + note + " ";
    for (std::size_t p; (p = text.find("--")) != std::string::npos;) text.replace(p, 2, "- -");  // not allowed in a comment
    doc.insert_child_before(pugi::node_comment, root).set_value(text.c_str());
  }
  AtomicFile out(outputPath);
  doc.save(out.stream(), "\t", pugi::format_default);
  if (!out.stream()) throw InputError(inputMessage(outputPath, "", "cannot write the file"));
  out.commit();
}

}  // namespace myoknee::io
