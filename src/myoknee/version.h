// The library's version, as CMakeLists.txt's project(VERSION) declares it. `myoknee --version`
// prints it, and every file the library and the tool write names it where its format has room:
// the .sto/.mot header key `myokneeVersion`, a comment in XML (.osim, .xml, .vtp, .pvd), the .trc's
// first line, the binary .stl header, the first line of text reports, a field in JSON and a
// column of the study's runs.csv (docs/cli.md, "Versions in the outputs").
#pragma once

#include <string>

namespace myoknee {

/// The project version, e.g. "0.1.0".
const char* version();

/// "myoknee 0.1.0": how an output file names the program that wrote it.
std::string writtenBy();

/// "<!-- written by myoknee 0.1.0 -->": the comment XML outputs carry after their declaration.
std::string xmlWrittenByComment();

}  // namespace myoknee
