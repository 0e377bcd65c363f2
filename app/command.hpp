#pragma once
// The `air` executable's tiny subcommand registry. Each subcommand lives in its own cmd_*.cpp and
// exposes one Command; command_registry.cpp lists them. A Command adds its options to the CLI11
// subcommand it is given and, when that subcommand is picked, stores the action main() runs.
// Actions return the exit code and throw for failures; only main() turns those into an exit.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace air::app {

using Action = std::function<int()>;

struct Command {
  const char* name;
  const char* summary;
  /// Adds options (and nested subcommands) to `sub`; sets `chosen` from a CLI11 callback.
  void (*attach)(CLI::App& sub, Action& chosen);
};

/// Every subcommand, in the order `air --help` lists them.
const std::vector<Command>& commands();

/// Adds the `--json FILE` option every computing subcommand has.
void addJsonOption(CLI::App& sub, std::string& path);
/// Writes `report` to `path` (pretty, atomic); does nothing for an empty path. An object gains
/// "peak_memory_mib", the process's peak resident memory so far (VmHWM), unless it has one.
void writeJson(const std::string& path, const nlohmann::json& report);

/// "air <version>": what --version prints and what "creator" fields say.
std::string versionString();

}  // namespace air::app
