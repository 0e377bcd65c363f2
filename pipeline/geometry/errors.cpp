#include "geometry/errors.hpp"

#include <utility>

namespace air {

namespace {
std::string describe(const std::string& file, const std::string& field, const std::string& reason) {
  std::string msg = file;
  if (!field.empty()) msg += ": field '" + field + "'";
  msg += ": " + reason;
  return msg;
}
}  // namespace

FileError::FileError(std::string file, std::string field, const std::string& reason)
    : std::runtime_error(describe(file, field, reason)),
      file_(std::move(file)),
      field_(std::move(field)) {}

}  // namespace air
