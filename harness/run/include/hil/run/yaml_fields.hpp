// The checked YAML reader behind every input file of the harness (scenarios, profiles, campaign specs):
// each key must be read exactly once, unknown keys are errors, and every error names the file, the line
// and the field (ConfigError). Private to the harness's sources.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>

#include "hil/run/scenario.hpp"

namespace hil::harness {

// One YAML mapping being read: every key must be read exactly once, unknown keys are errors.
class Fields {
 public:
  Fields(const YAML::Node& node, std::string path, const std::filesystem::path& file)
      : node_(node), path_(std::move(path)), file_(file) {
    if (!node_.IsMap()) fail(node_, path_.empty() ? "(top level)" : path_, "must be a mapping of fields");
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field, const std::string& message) const {
    throw ConfigError(file_, at.Mark().line >= 0 ? at.Mark().line + 1 : line(), field, message);
  }
  int line() const { return node_.Mark().line + 1; }
  std::string name(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }

  YAML::Node raw(const std::string& key) {
    read_.insert(key);
    return node_[key];
  }

  template <typename T>
  T required(const std::string& key) {
    if (!has(key)) throw ConfigError(file_, line(), name(key), "required field is missing");
    return convert<T>(raw(key), key);
  }

  template <typename T>
  T optional(const std::string& key, T fallback) {
    return has(key) ? convert<T>(raw(key), key) : fallback;
  }

  // A number that must satisfy lo <= x <= hi.
  double number(const std::string& key, double lo, double hi, std::optional<double> fallback = std::nullopt) {
    if (!has(key) && fallback) return *fallback;
    const YAML::Node at = node_[key];
    const double x = required<double>(key);
    if (!std::isfinite(x) || x < lo || x > hi) {
      fail(at, name(key), "must be in [" + format(lo) + ", " + format(hi) + "], got " + at.Scalar());
    }
    return x;
  }

  std::string choice(const std::string& key, const std::set<std::string>& allowed,
                     std::optional<std::string> fallback = std::nullopt) {
    if (!has(key) && fallback) return *fallback;
    const YAML::Node at = node_[key];
    const auto value = required<std::string>(key);
    if (!allowed.count(value)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(at, name(key), "must be one of " + list + ", got '" + value + "'");
    }
    return value;
  }

  Fields child(const std::string& key) {
    if (!has(key)) throw ConfigError(file_, line(), name(key), "required section is missing");
    return Fields(raw(key), name(key), file_);
  }

  // Rejects keys that were never read: a typo must not be silently ignored.
  void finish() const {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const auto key = it->first.as<std::string>();
      if (!read_.count(key)) fail(it->first, name(key), "unknown field");
    }
  }

  const std::filesystem::path& file() const { return file_; }

 private:
  template <typename T>
  T convert(const YAML::Node& value, const std::string& key) {
    try {
      return value.as<T>();
    } catch (const YAML::Exception&) {
      fail(value, name(key), std::is_same_v<T, std::string> ? "must be a text" : "must be a number, got '" + value.Scalar() + "'");
    }
  }
  static std::string format(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }

  YAML::Node node_;
  std::string path_;
  std::filesystem::path file_;
  std::set<std::string> read_;
};

inline YAML::Node parse_file(const std::filesystem::path& file) {
  // A folder (a path like `..`) opens as a stream whose reads fail inside yaml-cpp, which then leaks
  // its read buffer; a device could block. Only a regular file is read.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw ConfigError(file, 0, "(file)", "is not a regular file");
  std::ifstream in(file);
  if (!in) throw ConfigError(file, 0, "(file)", "cannot be read");
  try {
    return YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file, e.mark.line + 1, "(syntax)", e.msg);
  }
}

}  // namespace hil::harness
