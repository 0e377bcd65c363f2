#pragma once
// Typed errors for expected failures: a user can act on the message (design.md §3).
#include <stdexcept>
#include <string>

namespace air {

/// A file could not be read or is malformed. what() names the file and, where known, the field.
class FileError : public std::runtime_error {
 public:
  FileError(std::string file, std::string field, const std::string& reason);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::string field_;
};

/// Input that is well-formed but cannot be used (a degenerate configuration, an invalid value).
class InvalidInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace air
