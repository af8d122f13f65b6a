// Force elements of an .osim (interim: not read yet).
#include "myoknee/io/osim_reader.h"

namespace myoknee::io::detail {

void readWrapObjectSet(OsimContext&, pugi::xml_node, const std::string&) {}
model::PathSpec readGeometryPath(OsimContext&, pugi::xml_node, const std::string&) { return {}; }
void readForce(OsimContext&, pugi::xml_node) {}
void readContactMesh(OsimContext&, pugi::xml_node, const std::string&) {}

}  // namespace myoknee::io::detail
