// myoknee: the command-line tool. One subcommand per job; each has --help.
#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"myoknee: EMG-assisted 12-DoF knee musculoskeletal simulation"};
  app.set_version_flag("--version", std::string(MYOKNEE_VERSION));
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
