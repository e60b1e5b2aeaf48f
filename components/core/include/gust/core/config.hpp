// Strict YAML configuration: every component config is a plain struct filled from one
// YAML file through ConfigNode. Unknown keys, missing required keys, wrong types and
// out-of-range values throw ConfigError whose message names the file, the key path and
// what is allowed, so an app can exit non-zero before it touches DDS.
//
//   gust::ConfigNode root = gust::ConfigNode::load_file("config/nmpc.yaml");
//   cfg.horizon = root.get<int>("horizon", 20, gust::in_range(1, 200));
//   cfg.mass = root.required<double>("mass", gust::positive());
//   gust::ConfigNode w = root.child("weights");   // missing child -> empty map
//   ...
//   root.finish();  // rejects every key of the whole tree that was never read
//
// Every YAML text the project reads (component configs, scenarios, launch files and
// their --set values, message YAML of gust_topic pub) is parsed by parse_yaml() or
// checked with find_duplicate_key(): a mapping key given twice in one map (or a list, map
// or null used as a key) is an error naming the file, the key path and both lines, e.g.
//   config/nmpc.yaml: duplicate key 'weights.position' at line 12 (first at line 9)
// (yaml-cpp itself would silently keep the first value).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace gust {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A rule checks a value; it returns an empty string when the value is allowed, or a
// description of what is allowed ("in [1, 200]").
template <class T>
using Rule = std::function<std::string(const T&)>;

template <class T>
Rule<T> in_range(T lo, T hi) {
  return [lo, hi](const T& v) -> std::string {
    if (v >= lo && v <= hi) return {};
    return "a value in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  };
}
Rule<double> positive();
Rule<double> non_negative();
Rule<int> positive_int();
Rule<std::string> one_of(std::vector<std::string> allowed);
// Every component of a vector finite (NaN/inf rejected for all doubles anyway).
Rule<Eigen::Vector3d> non_negative_vec();

// Parses one YAML document; throws ConfigError naming `origin` on a syntax error (line
// and column) or on a duplicate mapping key anywhere in it (key path and both lines).
YAML::Node parse_yaml(const std::string& text, const std::string& origin);

// The first mapping key repeated within one map anywhere under `node`, described as
// "duplicate key 'a.b' at line 7 (first at line 3)" (lines 1-based, columns added when
// both are on one line), or the first key that is not a scalar ("key at line 2, column 3
// in 'weights' is a list: keys must be scalars"); empty when every key is a unique
// scalar. For callers that report errors without exceptions (message YAML).
std::string find_duplicate_key(const YAML::Node& node);

namespace detail {
struct ConfigDoc;
}

class ConfigNode {
 public:
  // Parse a file; throws ConfigError naming the file on I/O or YAML syntax errors and
  // on duplicate keys (parse_yaml).
  static ConfigNode load_file(const std::string& path);
  // Parse YAML text; `origin` names it in messages (e.g. "<inline>").
  static ConfigNode load_string(const std::string& text, const std::string& origin);

  ConfigNode(const ConfigNode&);
  ConfigNode& operator=(const ConfigNode&);
  ConfigNode(ConfigNode&&) noexcept;
  ConfigNode& operator=(ConfigNode&&) noexcept;
  ~ConfigNode();

  bool has(const std::string& key) const;
  // Optional key: `fallback` when absent. Supported T: bool, int, int64_t, uint32_t,
  // double, std::string, Eigen::Vector3d (a 3-element list), std::vector<double>,
  // std::vector<std::string>.
  template <class T>
  T get(const std::string& key, const T& fallback, const Rule<T>& rule = {}) const;
  template <class T>
  T required(const std::string& key, const Rule<T>& rule = {}) const;

  // A nested map. When absent: an empty map (so all its gets take defaults) unless
  // `must_exist`. Throws if the key holds something other than a map.
  ConfigNode child(const std::string& key, bool must_exist = false) const;
  // A list of maps (e.g. obstacles); empty when absent.
  std::vector<ConfigNode> list(const std::string& key) const;
  // The keys of this map, for maps keyed by name.
  std::vector<std::string> keys() const;

  // Dotted path of this node from the document root ("" for the root).
  const std::string& path() const { return path_; }
  const std::string& origin() const;

  // Throws ConfigError for the first key anywhere in the document never read through
  // this API, naming the allowed keys at that level. Call once, after loading.
  void finish() const;

  // Error helper for cross-field checks: "file: key 'a.b': message".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  ConfigNode(std::shared_ptr<detail::ConfigDoc> doc, std::unique_ptr<YAML::Node> node,
             std::string path);
  std::string key_path(const std::string& key) const;
  YAML::Node lookup(const std::string& key) const;
  template <class T>
  T convert(const YAML::Node& n, const std::string& key, const Rule<T>& rule) const;

  std::shared_ptr<detail::ConfigDoc> doc_;
  std::unique_ptr<YAML::Node> node_;
  std::string path_;
};

}  // namespace gust
