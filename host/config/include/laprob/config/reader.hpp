#pragma once
/// @file
/// A strict reader over a YAML configuration file (yaml-cpp): every value is read with its unit and
/// range, every error names the file, line and key, and keys nobody read are errors (a typo is
/// never silently ignored). Used at start-up only; errors are exceptions (the program's boundary).

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace laprob::config {

/// A configuration error: "file:line:column: key.path: message".
class Error : public std::runtime_error {
 public:
  Error(const std::string& file, int line, int column, const std::string& key_path, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when unknown
  const std::string& key_path() const { return key_path_; }

 private:
  std::string file_;
  int line_;
  std::string key_path_;
};

/// A map section of the file. Reading a key marks it used; `finish()` rejects the unused ones.
class Section {
 public:
  /// Parses `path`; a syntax error or a top level that is not a map is an Error.
  static Section load_file(const std::string& path);
  /// Parses YAML text; `name` stands for the file in messages.
  static Section load_string(const std::string& text, const std::string& name);

  /// A required sub-map.
  Section section(const std::string& key);
  /// An optional sub-map.
  std::optional<Section> optional_section(const std::string& key);
  /// Whether the key is present (does not mark it used).
  bool has(const std::string& key) const;

  /// A number in [min, max]; absent: `fallback` (no fallback: required). `unit` is shown in errors.
  double number(const std::string& key, std::optional<double> fallback, double min, double max, const char* unit);
  /// An integer in [min, max].
  std::int64_t integer(const std::string& key, std::optional<std::int64_t> fallback, std::int64_t min,
                       std::int64_t max);
  /// true / false.
  bool boolean(const std::string& key, std::optional<bool> fallback);
  /// A string; when `choices` is not empty it must be one of them.
  std::string text(const std::string& key, std::optional<std::string> fallback,
                   const std::vector<std::string>& choices = {});
  /// A list of exactly `n` numbers, each in [min, max].
  std::vector<double> numbers(const std::string& key, std::optional<std::vector<double>> fallback, std::size_t n,
                              double min, double max, const char* unit);
  /// A pose `{position_m: [x, y, z], rpy_deg: [roll, pitch, yaw]}` (fixed-axis X-Y-Z, i.e.
  /// R = Rz(yaw) Ry(pitch) Rx(roll)); absent: `fallback`.
  Eigen::Isometry3d pose(const std::string& key, std::optional<Eigen::Isometry3d> fallback);

  /// Throws for the first key of this section (and of every sub-section read) that was never read.
  void finish() const;

  /// An Error located at `key` of this section (or at the section itself when `key` is empty).
  Error error(const std::string& key, const std::string& message) const;

  const std::string& path() const { return path_; }

 private:
  struct Shared;
  Section(std::shared_ptr<Shared> shared, YAML::Node node, std::string path);
  YAML::Node lookup(const std::string& key);
  std::string key_path(const std::string& key) const;

  std::shared_ptr<Shared> shared_;
  YAML::Node node_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
  std::shared_ptr<std::vector<Section>> children_;
};

}  // namespace laprob::config
