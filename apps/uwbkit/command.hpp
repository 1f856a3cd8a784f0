// Subcommand registry of the uwbkit binary. Each cmd_<name>.cpp defines one subcommand with a
// static `Command` object; main() builds the CLI from the registry. A subcommand's setup adds
// its options to the CLI::App it is given and sets the callback that runs it; the callback
// returns the process exit code through `exit_code`.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace uwbkit {

struct Command {
  using Setup = std::function<void(CLI::App& sub, int& exit_code)>;
  Command(std::string name, std::string description, Setup setup);
};

struct CommandEntry {
  std::string name;
  std::string description;
  Command::Setup setup;
};

std::vector<CommandEntry>& command_registry();

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    ///< ran, but the job failed (e.g. a check not met)
inline constexpr int kExitBadInput = 2;   ///< bad input or usage: one clear line on stderr

}  // namespace uwbkit
