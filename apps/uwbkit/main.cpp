// uwbkit: the command line. Each subcommand lives in its own cmd_<name>.cpp and registers
// itself in the command registry (command.hpp); main builds the CLI, runs the chosen one and
// turns errors into one clear line and a non-zero exit code.
#include <algorithm>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "uwb/io/error.hpp"

namespace uwbkit {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

Command::Command(std::string name, std::string description, Setup setup) {
  command_registry().push_back({std::move(name), std::move(description), std::move(setup)});
}

}  // namespace uwbkit

int main(int argc, char** argv) {
  using namespace uwbkit;
  CLI::App app{"uwbkit: ultra-wideband positioning toolkit and engine"};
  app.set_version_flag("--version", std::string("uwbkit ") + UWBKIT_VERSION);
  app.require_subcommand(1);
  int exit_code = kExitOk;
  // By name: registration order is static initialisation order, which the build decides
  // (link order; unity builds, UWB_UNITY_APP).
  auto& commands = command_registry();
  std::sort(commands.begin(), commands.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.name < b.name; });
  for (auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    c.setup(*sub, exit_code);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  } catch (const uwb::io::InputError& e) {
    std::cerr << "uwbkit: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "uwbkit: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "uwbkit: error: " << e.what() << "\n";
    return kExitFailure;
  }
  return exit_code;
}
