// The checked YAML reader behind every input file of the harness (scenarios, profiles, campaign specs):
// each key must be read exactly once, unknown keys are errors, and every error names the file, the line
// and the field (ConfigError). Private to the harness's sources.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "hil/run/scenario.hpp"

namespace hil::harness {

// A number field's closed range and unit ("" for none), shared by a file's field and the option that
// overrides it so both say the same thing.
struct Range {
  double lo, hi;
  const char* unit = "";
};

inline std::string format_number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// "" when x lies in r (NaN and infinities never do), else "must be in [lo, hi] unit, got TEXT".
inline std::string range_problem(double x, const Range& r, const std::string& text) {
  if (std::isfinite(x) && x >= r.lo && x <= r.hi) return "";
  return "must be in [" + format_number(r.lo) + ", " + format_number(r.hi) + "]" + (*r.unit ? " " : "") + r.unit +
         ", got " + text;
}

// "" when `file` is a regular file (after symlinks), else why not: checked with stat before opening,
// since opening a FIFO blocks and a directory opens but reads nothing.
inline std::string not_a_regular_file(const std::filesystem::path& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (status.type() == std::filesystem::file_type::not_found) return "does not exist";
  if (ec) return "cannot be read (" + ec.message() + ")";
  if (status.type() == std::filesystem::file_type::directory) return "is a directory, not a file";
  if (status.type() != std::filesystem::file_type::regular) return "is not a regular file (a FIFO, socket or device)";
  return "";
}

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
    return number(key, Range{lo, hi}, fallback);
  }
  double number(const std::string& key, const Range& range, std::optional<double> fallback = std::nullopt) {
    if (!has(key) && fallback) return *fallback;
    const YAML::Node at = node_[key];
    const double x = required<double>(key);
    if (const auto problem = range_problem(x, range, at.Scalar()); !problem.empty()) fail(at, name(key), problem);
    return x;
  }

  // number(), and a whole one (a count: periods, retries, a subject's index).
  double whole_number(const std::string& key, double lo, double hi, std::optional<double> fallback = std::nullopt) {
    const double x = number(key, lo, hi, fallback);
    if (has(key) && x != std::floor(x)) fail(node_[key], name(key), "must be a whole number, got " + node_[key].Scalar());
    return x;
  }

  // A list of exactly `count` numbers; `shape` says what is expected ("must be [x, y, z] in mm").
  std::vector<double> numbers(const std::string& key, size_t count, const std::string& shape) {
    const YAML::Node at = has(key) ? raw(key) : YAML::Node();
    if (!at.IsSequence() || at.size() != count) fail(at, name(key), shape);
    std::vector<double> out;
    for (size_t i = 0; i < count; ++i) {
      try {
        out.push_back(at[i].as<double>());
      } catch (const YAML::Exception&) {
        fail(at[i], name(key), shape + ", got '" + at[i].Scalar() + "'");
      }
    }
    return out;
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
      if constexpr (std::is_same_v<T, std::string>) {
        if (!value.IsScalar()) throw YAML::Exception(value.Mark(), "");  // as<std::string> reads a list as ""
      }
      return value.as<T>();
    } catch (const YAML::Exception&) {
      const std::string got = ", got '" + value.Scalar() + "'";
      if constexpr (std::is_same_v<T, std::string>) fail(value, name(key), "must be a text");
      if constexpr (std::is_same_v<T, bool>) fail(value, name(key), "must be on, off, true or false" + got);
      fail(value, name(key), "must be a number" + got);
    }
  }

  YAML::Node node_;
  std::string path_;
  std::filesystem::path file_;
  std::set<std::string> read_;
};

// yaml-cpp keeps the first of two equal keys, so a second value (out of range, say) would be ignored:
// refuse duplicates, and keys that are lists or mappings, everywhere below `node`.
inline void check_keys(const YAML::Node& node, const std::string& path, const std::filesystem::path& file) {
  auto line_of = [](const YAML::Node& n) { return n.Mark().line + 1; };
  if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) check_keys(node[i], path + "[" + std::to_string(i) + "]", file);
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const YAML::Node key = it->first;  // a copy: the iterator's value is a temporary
    if (!key.IsScalar()) throw ConfigError(file, line_of(key), "(key)", "must be a text, not a list, mapping or null");
    const std::string field = path.empty() ? key.Scalar() : path + "." + key.Scalar();
    const auto [seen, fresh] = first_line.emplace(key.Scalar(), line_of(key));
    if (!fresh) {
      throw ConfigError(file, line_of(key), field, "duplicate key (first at line " + std::to_string(seen->second) + ")");
    }
    check_keys(it->second, field, file);
  }
}

// Parses one input file, refusing anything but a regular file before opening it.
inline YAML::Node parse_file(const std::filesystem::path& file) {
  if (const auto problem = not_a_regular_file(file); !problem.empty()) {
    throw ConfigError(file, 0, "(file)", problem == "does not exist" ? "cannot be read: it does not exist" : problem);
  }
  std::ifstream in(file);
  if (!in) throw ConfigError(file, 0, "(file)", "cannot be read");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file, e.mark.line + 1, "(syntax)", e.msg);
  }
  check_keys(root, "", file);
  return root;
}

}  // namespace hil::harness
