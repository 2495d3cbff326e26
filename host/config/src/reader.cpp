#include "laprob/config/reader.hpp"

#include <fmt/format.h>

#include <cmath>

namespace laprob::config {

namespace {

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return fmt::format("'{}'", n.Scalar());
  if (n.IsSequence()) return "a list";
  return "a map";
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

Error::Error(const std::string& file, int line, int column, const std::string& key_path, const std::string& message)
    : std::runtime_error(line > 0 ? fmt::format("{}:{}:{}: {}: {}", file, line, column, key_path, message)
                                  : fmt::format("{}: {}: {}", file, key_path, message)),
      file_(file),
      line_(line),
      key_path_(key_path) {}

struct Section::Shared {
  std::string file;
};

Section::Section(std::shared_ptr<Shared> shared, YAML::Node node, std::string path)
    : shared_(std::move(shared)),
      node_(std::move(node)),
      path_(std::move(path)),
      used_(std::make_shared<std::set<std::string>>()),
      children_(std::make_shared<std::vector<Section>>()) {}

Section Section::load_string(const std::string& text, const std::string& name) {
  auto shared = std::make_shared<Shared>();
  shared->file = name;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(name, e.mark.line + 1, e.mark.column + 1, "(syntax)", e.msg);
  }
  if (!root.IsMap()) throw Error(name, 0, 0, "(top level)", "expected a map of sections, found " + describe(root));
  return Section(shared, root, "");
}

Section Section::load_file(const std::string& path) {
  auto shared = std::make_shared<Shared>();
  shared->file = path;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw Error(path, 0, 0, "(file)", "cannot open the file");
  } catch (const YAML::Exception& e) {
    throw Error(path, e.mark.line + 1, e.mark.column + 1, "(syntax)", e.msg);
  }
  if (!root.IsMap()) throw Error(path, 0, 0, "(top level)", "expected a map of sections, found " + describe(root));
  return Section(shared, root, "");
}

std::string Section::key_path(const std::string& key) const {
  if (key.empty()) return path_.empty() ? "(top level)" : path_;
  return path_.empty() ? key : path_ + "." + key;
}

Error Section::error(const std::string& key, const std::string& message) const {
  // Never assign one YAML::Node to another: yaml-cpp writes through to the referenced node.
  const YAML::Node& self = node_;
  const bool at_key = !key.empty() && self.IsMap() && self[key].IsDefined();
  const YAML::Mark m = at_key ? self[key].Mark() : self.Mark();
  return Error(shared_->file, m.is_null() ? 0 : m.line + 1, m.is_null() ? 0 : m.column + 1, key_path(key), message);
}

bool Section::has(const std::string& key) const {
  const YAML::Node& self = node_;
  return self[key].IsDefined() && !self[key].IsNull();
}

YAML::Node Section::lookup(const std::string& key) {
  used_->insert(key);
  const YAML::Node& self = node_;  // const: a missing key must not be created
  return self[key];
}

Section Section::section(const std::string& key) {
  std::optional<Section> s = optional_section(key);
  if (!s) throw error("", fmt::format("missing required section '{}'", key));
  return *s;
}

std::optional<Section> Section::optional_section(const std::string& key) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) return std::nullopt;
  if (!n.IsMap()) throw error(key, "expected a map, found " + describe(n));
  Section child(shared_, n, key_path(key));
  children_->push_back(child);
  return child;
}

double Section::number(const std::string& key, std::optional<double> fallback, double min, double max,
                       const char* unit) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) throw error("", fmt::format("missing required key '{}' ({})", key, unit));
    return *fallback;
  }
  double v = 0.0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw error(key, fmt::format("expected a number in {}, found {}", unit, describe(n)));
  }
  if (!std::isfinite(v)) throw error(key, "must be a finite number");
  if (v < min || v > max) throw error(key, fmt::format("{} {} is outside [{}, {}] {}", v, unit, min, max, unit));
  return v;
}

std::int64_t Section::integer(const std::string& key, std::optional<std::int64_t> fallback, std::int64_t min,
                              std::int64_t max) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) throw error("", fmt::format("missing required key '{}'", key));
    return *fallback;
  }
  std::int64_t v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    v = n.as<std::int64_t>();
  } catch (const YAML::Exception&) {
    throw error(key, fmt::format("expected an integer, found {}", describe(n)));
  }
  if (v < min || v > max) throw error(key, fmt::format("{} is outside [{}, {}]", v, min, max));
  return v;
}

bool Section::boolean(const std::string& key, std::optional<bool> fallback) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) throw error("", fmt::format("missing required key '{}'", key));
    return *fallback;
  }
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    throw error(key, fmt::format("expected true or false, found {}", describe(n)));
  }
}

std::string Section::text(const std::string& key, std::optional<std::string> fallback,
                          const std::vector<std::string>& choices) {
  const YAML::Node n = lookup(key);
  std::string v;
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) throw error("", fmt::format("missing required key '{}'", key));
    v = *fallback;
  } else {
    if (!n.IsScalar()) throw error(key, "expected a string, found " + describe(n));
    v = n.Scalar();
  }
  if (!choices.empty()) {
    bool ok = false;
    for (const std::string& c : choices) ok |= (c == v);
    if (!ok) throw error(key, fmt::format("'{}' is not one of: {}", v, join(choices)));
  }
  return v;
}

std::vector<double> Section::numbers(const std::string& key, std::optional<std::vector<double>> fallback,
                                     std::size_t n_expected, double min, double max, const char* unit) {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (!fallback) throw error("", fmt::format("missing required key '{}' ({} numbers, {})", key, n_expected, unit));
    return *fallback;
  }
  if (!n.IsSequence() || n.size() != n_expected) {
    throw error(key, fmt::format("expected a list of {} numbers in {}, found {}", n_expected, unit, describe(n)));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    try {
      v = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw error(key, fmt::format("element {} is not a number: {}", i, describe(n[i])));
    }
    if (!std::isfinite(v) || v < min || v > max) {
      throw error(key, fmt::format("element {} = {} {} is outside [{}, {}] {}", i, v, unit, min, max, unit));
    }
    out.push_back(v);
  }
  return out;
}

Eigen::Isometry3d Section::pose(const std::string& key, std::optional<Eigen::Isometry3d> fallback) {
  std::optional<Section> s = optional_section(key);
  if (!s) {
    if (!fallback) throw error("", fmt::format("missing required pose '{}'", key));
    return *fallback;
  }
  const std::vector<double> p = s->numbers("position_m", std::nullopt, 3, -100.0, 100.0, "m");
  const std::vector<double> r = s->numbers("rpy_deg", std::vector<double>{0, 0, 0}, 3, -360.0, 360.0, "deg");
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  t.linear() = (Eigen::AngleAxisd(r[2] * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(r[1] * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(r[0] * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

void Section::finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (used_->count(key) == 0) {
      std::vector<std::string> known(used_->begin(), used_->end());
      const YAML::Mark m = it->first.Mark();
      throw Error(shared_->file, m.line + 1, m.column + 1, key_path(key),
                  known.empty() ? "unknown key" : fmt::format("unknown key (known here: {})", join(known)));
    }
  }
  for (const Section& c : *children_) c.finish();
}

}  // namespace laprob::config
