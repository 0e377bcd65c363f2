#pragma once
// Private to widgets/console's .cpp files (keeps yaml-cpp out of the public headers): a YAML file
// read with the console's error conventions.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "geometry/errors.hpp"

namespace air::console {

/// The file's root node. Throws FileError naming the file when it is missing or not YAML.
inline YAML::Node loadYamlFile(const std::string& path) {
  if (!std::filesystem::exists(path)) throw FileError(path, "", "does not exist");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw FileError(path, "", "is not valid YAML: " + std::string(e.what()));
  }
}

}  // namespace air::console
