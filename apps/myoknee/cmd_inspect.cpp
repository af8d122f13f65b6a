// myoknee inspect (placeholder until implemented).
#include "commands.h"

#include <iostream>

namespace myoknee::cli {

Command addInspect(CLI::App& app) {
  Command c;
  c.app = app.add_subcommand("inspect", "(not implemented yet)");
  c.run = [] { std::cerr << "not implemented yet\n"; return 1; };
  return c;
}

}  // namespace myoknee::cli
