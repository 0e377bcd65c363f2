#include "content/yaml_field.hpp"

#include <cmath>
#include <filesystem>
#include <utility>

#include "geometry/errors.hpp"

namespace air {

YamlField::YamlField(const std::string* file, const YAML::Node& node, std::string path, int line)
    : file_(file), node_(node), path_(std::move(path)), line_(line) {
  if (node_.IsDefined() && node_.Mark().line >= 0) line_ = node_.Mark().line;
}

void YamlField::fail(const std::string& reason) const {
  std::string why = reason;
  if (line_ >= 0) why += " (line " + std::to_string(line_ + 1) + ")";
  throw FileError(*file_, path_, why);
}

void YamlField::requireMap() const {
  if (!node_.IsMap()) fail("must be a map of key: value");
}

void YamlField::allowOnly(std::initializer_list<const char*> known) const {
  requireMap();
  for (const auto& kv : node_) {
    std::string key;
    if (!YAML::convert<std::string>::decode(kv.first, key))
      YamlField(file_, kv.first, path_, line_).fail("keys must be strings");
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok) {
      std::string list;
      for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
      YamlField(file_, kv.first, join(key), line_).fail("unknown key (known here: " + list + ")");
    }
  }
}

bool YamlField::has(const char* key) const {
  requireMap();
  const YAML::Node& n = node_;  // const access: no insertion of missing keys
  const YAML::Node child = n[key];
  return child.IsDefined() && !child.IsNull();
}

YamlField YamlField::operator[](const char* key) const {
  requireMap();
  const YAML::Node& n = node_;
  return YamlField(file_, n[key], join(key), line_);
}

YamlField YamlField::need(const char* key) const {
  YamlField f = (*this)[key];
  if (!f.defined()) f.fail("missing");
  return f;
}

std::size_t YamlField::size() const {
  if (!node_.IsSequence()) fail("must be a list");
  return node_.size();
}

YamlField YamlField::at(std::size_t i) const {
  const YAML::Node& n = node_;
  return YamlField(file_, n[i], path_ + "[" + std::to_string(i) + "]", line_);
}

double YamlField::number() const {
  double v = 0.0;
  if (!node_.IsScalar() || !YAML::convert<double>::decode(node_, v)) fail("must be a number");
  if (!std::isfinite(v)) fail("must be finite");
  return v;
}

double YamlField::positive() const {
  const double v = number();
  if (!(v > 0.0)) fail("must be positive");
  return v;
}

int YamlField::integer() const {
  int v = 0;
  if (!node_.IsScalar() || !YAML::convert<int>::decode(node_, v)) fail("must be an integer");
  return v;
}

bool YamlField::boolean() const {
  bool v = false;
  if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, v)) fail("must be true or false");
  return v;
}

std::string YamlField::text() const {
  if (!node_.IsScalar()) fail("must be a string");
  return node_.Scalar();
}

Eigen::Vector3d YamlField::vector3() const {
  if (!node_.IsSequence() || node_.size() != 3) fail("must be a list of 3 numbers [x, y, z]");
  return {at(0).number(), at(1).number(), at(2).number()};
}

Eigen::Vector3d YamlField::direction() const {
  const Eigen::Vector3d v = vector3();
  if (v.norm() < 1e-9) fail("must be a non-zero direction");
  return v.normalized();
}

Eigen::Vector3f YamlField::color() const {
  if (!node_.IsSequence() || node_.size() != 3) fail("must be a list of 3 numbers [r, g, b]");
  Eigen::Vector3f c;
  for (int i = 0; i < 3; ++i) {
    const YamlField e = at(static_cast<std::size_t>(i));
    const double v = e.number();
    if (v < 0.0 || v > 1.0) e.fail("must be in [0, 1] (linear RGB)");
    c[i] = static_cast<float>(v);
  }
  return c;
}

std::string YamlField::join(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

YAML::Node loadYamlFile(const std::string& file, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw FileError(file, "", std::string(what) + " not found");
  try {
    return YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw FileError(file, "",
                    "not valid YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

}  // namespace air
