#include "myoknee/version.h"

// CMakeLists.txt sets MYOKNEE_VERSION_STRING on this file alone, so a new version rebuilds one file.
#ifndef MYOKNEE_VERSION_STRING
#error "MYOKNEE_VERSION_STRING is set by CMakeLists.txt"
#endif

namespace myoknee {

const char* version() { return MYOKNEE_VERSION_STRING; }

std::string writtenBy() { return std::string("myoknee ") + MYOKNEE_VERSION_STRING; }

std::string xmlWrittenByComment() { return "<!-- written by " + writtenBy() + " -->"; }

}  // namespace myoknee
