#include "command.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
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
      simCommand(),  recordCommand(), calibrateCommand(), consoleCommand(), runCommand(),
      evalCommand(), playCommand(),   infoCommand(),      devicesCommand(), doctorCommand(),
  };
  return all;
}

void addJsonOption(CLI::App& sub, std::string& path) {
  sub.add_option("--json", path, "Also write a machine-readable summary (JSON) to FILE")
      ->type_name("FILE");
}

namespace {

/// The process's peak resident memory so far, MiB (Linux VmHWM: this program's own, from its
/// start, whatever started it); 0 where /proc does not tell.
double peakResidentMiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  return 0.0;
}

}  // namespace

void writeJson(const std::string& path, const nlohmann::json& given) {
  if (path.empty()) return;
  nlohmann::json report = given;
  if (report.is_object() && !report.contains("peak_memory_mib"))
    report["peak_memory_mib"] = peakResidentMiB();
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
