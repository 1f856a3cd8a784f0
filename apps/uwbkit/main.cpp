// uwbkit: the command line. Each subcommand lives in its own cmd_<name>.cpp and registers here.
#include <CLI/CLI.hpp>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"uwbkit: ultra-wideband positioning toolkit"};
  app.set_version_flag("--version", std::string("uwbkit ") + UWBKIT_VERSION);
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
