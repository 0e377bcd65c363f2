#pragma once
// A YAML node together with the field path that leads to it, so that every error names the file,
// the field (e.g. "pipes[1].segments[2].bend.radius") and the line. Internal to air_content: it
// includes yaml-cpp, so only its sources include it. io/sim/scene.cpp has the same conventions
// (unknown keys are errors; values are type- and range-checked where they are read).
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <initializer_list>
#include <string>

namespace air {

class YamlField {
 public:
  YamlField(const std::string* file, const YAML::Node& node, std::string path, int line = -1);

  const std::string& path() const { return path_; }
  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }

  /// Throws FileError(file, path, reason + " (line N)").
  [[noreturn]] void fail(const std::string& reason) const;

  void requireMap() const;
  /// A misspelt key (or one without its unit suffix) is an error, not an ignored default.
  void allowOnly(std::initializer_list<const char*> known) const;
  bool has(const char* key) const;
  YamlField operator[](const char* key) const;
  YamlField need(const char* key) const;  ///< fails with "missing" when absent

  std::size_t size() const;  ///< fails unless a list
  YamlField at(std::size_t i) const;

  double number() const;    ///< finite
  double positive() const;  ///< > 0
  int integer() const;
  bool boolean() const;
  std::string text() const;
  Eigen::Vector3d vector3() const;
  /// A direction of any non-zero length, normalised.
  Eigen::Vector3d direction() const;
  /// Linear RGB, each in [0, 1].
  Eigen::Vector3f color() const;

 private:
  std::string join(const std::string& key) const;

  const std::string* file_;
  YAML::Node node_;
  std::string path_;
  int line_ = -1;
};

/// Parses `file` as YAML; syntax errors become FileError with their line and column.
YAML::Node loadYamlFile(const std::string& file, const char* what);

}  // namespace air
