#include "command.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "geometry/errors.hpp"

namespace air::app {

// One line per subcommand; later ones (calibrate, run, eval, console, doctor) slot in here.
Command simCommand();
Command recordCommand();
Command calibrateCommand();
Command playCommand();
Command infoCommand();
Command runCommand();
Command evalCommand();
Command devicesCommand();
Command doctorCommand();
Command consoleCommand();

const std::vector<Command>& commands() {
  static const std::vector<Command> all = {
      simCommand(),  recordCommand(), calibrateCommand(), consoleCommand(), runCommand(),    evalCommand(),
      playCommand(), infoCommand(),   devicesCommand(),   doctorCommand(),
  };
  return all;
}

void addJsonOption(CLI::App& sub, std::string& path) {
  sub.add_option("--json", path, "Also write a machine-readable summary (JSON) to FILE")
      ->type_name("FILE");
}

void writeJson(const std::string& path, const nlohmann::json& report) {
  if (path.empty()) return;
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << report.dump(2) << '\n';
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      throw FileError(path, "", "cannot be written");
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw FileError(path, "", "cannot be written: " + ec.message());
  }
}

std::string versionString() {
  return std::string("air ") + AIR_VERSION;
}

}  // namespace air::app
