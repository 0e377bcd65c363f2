// air: the AIR command line (design.md §2, app/ is thin). One subcommand per job; this is the
// only place that decides the exit code: 0 on success; on failure one line "air: <reason>" on
// stderr and 1 (a failed job) or 2 (a bad command line).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "command.hpp"

namespace {

std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "AIR (Anywhere Immersive Reality): projection AR on a steerable projector-camera "
      "rig, or on the virtual rig when there is no hardware.",
      "air"};
  app.set_version_flag("--version", air::app::versionString());
  app.require_subcommand(1);
  air::app::Action chosen;
  for (const air::app::Command& cmd : air::app::commands()) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.summary);
    cmd.attach(*sub, chosen);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "air: " << oneLine(e.what()) << " (see air --help)\n";
    return 2;
  }
  if (!chosen) {
    std::cerr << "air: nothing to do (see air --help)\n";
    return 2;
  }
  try {
    return chosen();
  } catch (const std::exception& e) {
    std::cout.flush();
    std::cerr << "air: " << oneLine(e.what()) << "\n";
    return 1;
  }
}
