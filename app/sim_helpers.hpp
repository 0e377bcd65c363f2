#pragma once
// Shared by the subcommands that drive the virtual rig.
#include <chrono>
#include <filesystem>
#include <string>

#include "command.hpp"
#include "geometry/errors.hpp"

namespace air::app {

/// Makes `dir` ready for output: creates it; refuses one that is not empty unless `force`.
inline void prepareOutputFolder(const std::string& dir, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw FileError(dir, "", "exists and is not a folder");
    if (!force && !fs::is_empty(dir, ec))
      throw FileError(dir, "", "is not empty: choose a new folder or overwrite it (--force)");
  }
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec)) throw FileError(dir, "", "cannot be created");
}

/// `air sim mesh` (cmd_sim_mesh.cpp).
void attachSimMesh(CLI::App& sub, Action& chosen);

/// Milliseconds since `start`.
template <typename Clock>
double msSince(typename Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace air::app
