#include "gust/core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace gust {

namespace detail {
struct ConfigDoc {
  std::string origin;
  YAML::Node root;
  // Keys read (or asked for) at each map path: the allowed set used by finish().
  std::map<std::string, std::set<std::string>> known;
};
}  // namespace detail

namespace {

std::string join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& k : s) out += (out.empty() ? "" : ", ") + k;
  return out.empty() ? "(none)" : out;
}

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a map";
}

template <class T>
const char* type_name();
template <>
const char* type_name<bool>() { return "a boolean (true/false)"; }
template <>
const char* type_name<int>() { return "an integer"; }
template <>
const char* type_name<int64_t>() { return "an integer"; }
template <>
const char* type_name<uint32_t>() { return "a non-negative integer"; }
template <>
const char* type_name<double>() { return "a finite number"; }
template <>
const char* type_name<std::string>() { return "a string"; }
template <>
const char* type_name<Eigen::Vector3d>() { return "a list of 3 finite numbers [x, y, z]"; }
template <>
const char* type_name<std::vector<double>>() { return "a list of finite numbers"; }
template <>
const char* type_name<std::vector<std::string>>() { return "a list of strings"; }

// Scalar decoding that refuses what yaml-cpp would silently accept (e.g. 1.5 as int).
template <class T>
bool decode_scalar(const YAML::Node& n, T* out) {
  if (!n.IsScalar()) return false;
  try {
    *out = n.as<T>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return true;
}

template <class T>
bool decode(const YAML::Node& n, T* out) {
  return decode_scalar(n, out);
}
template <>
bool decode<double>(const YAML::Node& n, double* out) {
  return decode_scalar(n, out) && std::isfinite(*out);
}
template <>
bool decode<uint32_t>(const YAML::Node& n, uint32_t* out) {
  int64_t v = 0;
  if (!decode_scalar(n, &v) || v < 0 || v > static_cast<int64_t>(UINT32_MAX)) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}
template <>
bool decode<Eigen::Vector3d>(const YAML::Node& n, Eigen::Vector3d* out) {
  if (!n.IsSequence() || n.size() != 3) return false;
  for (int i = 0; i < 3; ++i)
    if (!decode<double>(n[i], &(*out)[i])) return false;
  return true;
}
template <>
bool decode<std::vector<double>>(const YAML::Node& n, std::vector<double>* out) {
  if (!n.IsSequence()) return false;
  out->resize(n.size());
  for (size_t i = 0; i < n.size(); ++i)
    if (!decode<double>(n[i], &(*out)[i])) return false;
  return true;
}

template <>
bool decode<std::vector<std::string>>(const YAML::Node& n, std::vector<std::string>* out) {
  if (!n.IsSequence()) return false;
  out->resize(n.size());
  for (size_t i = 0; i < n.size(); ++i)
    if (!decode_scalar(n[i], &(*out)[i])) return false;
  return true;
}

void check_unknown(const detail::ConfigDoc& doc, const YAML::Node& n, const std::string& path) {
  if (n.IsMap()) {
    auto it = doc.known.find(path);
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      const std::string sub = path.empty() ? key : path + "." + key;
      if (it == doc.known.end() || !it->second.count(key)) {
        std::set<std::string> allowed = it == doc.known.end() ? std::set<std::string>{} : it->second;
        throw ConfigError(doc.origin + ": unknown key '" + sub + "' (allowed here: " +
                          join(allowed) + ")");
      }
      check_unknown(doc, kv.second, sub);
    }
  } else if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i)
      check_unknown(doc, n[i], path + "[" + std::to_string(i) + "]");
  }
}

std::string position(const YAML::Mark& m, bool with_column) {
  std::string s = "line " + std::to_string(m.line + 1);
  if (with_column) s += ", column " + std::to_string(m.column + 1);
  return s;
}

// Depth-first over maps and lists; the first map holding a scalar key twice wins.
std::string duplicate_in(const YAML::Node& n, const std::string& path, int depth) {
  if (depth > 256) return {};  // aliases cannot nest deeper than the text; a guard only
  if (n.IsMap()) {
    std::map<std::string, YAML::Mark> seen;
    for (const auto& kv : n) {
      // A list, map or null as a key: no field has such a name, and yaml-cpp's
      // as<std::string>() on it throws (found by fuzz/fuzz_topic_yaml).
      if (!kv.first.IsScalar()) {
        const char* what = kv.first.IsSequence() ? "a list" : kv.first.IsMap() ? "a map" : "null";
        return "key at " + position(kv.first.Mark(), true) + (path.empty() ? "" : " in '" + path + "'") + " is " +
               what + ": keys must be scalars";
      }
      const std::string key = kv.first.Scalar();
      const std::string sub = path.empty() ? key : path + "." + key;
      const YAML::Mark at = kv.first.Mark();
      const auto [it, fresh] = seen.emplace(key, at);
      if (!fresh) {
        const bool same_line = it->second.line == at.line;
        return "duplicate key '" + sub + "' at " + position(at, same_line) + " (first at " +
               position(it->second, same_line) + ")";
      }
    }
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      std::string found = duplicate_in(kv.second, path.empty() ? key : path + "." + key, depth + 1);
      if (!found.empty()) return found;
    }
  } else if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) {
      std::string found = duplicate_in(n[i], path + "[" + std::to_string(i) + "]", depth + 1);
      if (!found.empty()) return found;
    }
  }
  return {};
}

}  // namespace

std::string find_duplicate_key(const YAML::Node& node) { return duplicate_in(node, "", 0); }

YAML::Node parse_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (const std::string dup = find_duplicate_key(root); !dup.empty()) throw ConfigError(origin + ": " + dup);
  return root;
}

Rule<double> positive() {
  return [](const double& v) { return v > 0 ? std::string{} : std::string{"a value > 0"}; };
}
Rule<double> non_negative() {
  return [](const double& v) { return v >= 0 ? std::string{} : std::string{"a value >= 0"}; };
}
Rule<int> positive_int() {
  return [](const int& v) { return v > 0 ? std::string{} : std::string{"an integer > 0"}; };
}
Rule<std::string> one_of(std::vector<std::string> allowed) {
  return [allowed](const std::string& v) -> std::string {
    if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return {};
    std::string s = "one of: ";
    for (size_t i = 0; i < allowed.size(); ++i) s += (i ? ", " : "") + allowed[i];
    return s;
  };
}
Rule<Eigen::Vector3d> non_negative_vec() {
  return [](const Eigen::Vector3d& v) {
    return (v.array() >= 0).all() ? std::string{} : std::string{"components >= 0"};
  };
}

ConfigNode::ConfigNode(std::shared_ptr<detail::ConfigDoc> doc, std::unique_ptr<YAML::Node> node,
                       std::string path)
    : doc_(std::move(doc)), node_(std::move(node)), path_(std::move(path)) {}

ConfigNode::ConfigNode(const ConfigNode& o)
    : doc_(o.doc_), node_(std::make_unique<YAML::Node>(*o.node_)), path_(o.path_) {}
ConfigNode& ConfigNode::operator=(const ConfigNode& o) {
  if (this != &o) {
    doc_ = o.doc_;
    node_ = std::make_unique<YAML::Node>(*o.node_);
    path_ = o.path_;
  }
  return *this;
}
ConfigNode::ConfigNode(ConfigNode&&) noexcept = default;
ConfigNode& ConfigNode::operator=(ConfigNode&&) noexcept = default;
ConfigNode::~ConfigNode() = default;

ConfigNode ConfigNode::load_string(const std::string& text, const std::string& origin) {
  auto doc = std::make_shared<detail::ConfigDoc>();
  doc->origin = origin;
  doc->root = parse_yaml(text, origin);
  if (doc->root.IsNull()) doc->root = YAML::Node(YAML::NodeType::Map);
  if (!doc->root.IsMap())
    throw ConfigError(origin + ": the top level must be a map of keys, got " +
                      describe(doc->root));
  auto node = std::make_unique<YAML::Node>(doc->root);
  doc->known[""];
  return ConfigNode(std::move(doc), std::move(node), "");
}

ConfigNode ConfigNode::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_string(ss.str(), path);
}

const std::string& ConfigNode::origin() const { return doc_->origin; }

std::string ConfigNode::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

YAML::Node ConfigNode::lookup(const std::string& key) const {
  doc_->known[path_].insert(key);
  return (*node_)[key];
}

bool ConfigNode::has(const std::string& key) const {
  const YAML::Node n = (*static_cast<const YAML::Node*>(node_.get()))[key];
  return n.IsDefined() && !n.IsNull();
}

void ConfigNode::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(doc_->origin + ": key '" + key_path(key) + "': " + message);
}

template <class T>
T ConfigNode::convert(const YAML::Node& n, const std::string& key, const Rule<T>& rule) const {
  T v{};
  if (!decode<T>(n, &v)) fail(key, std::string("expected ") + type_name<T>() + ", got " + describe(n));
  if (rule) {
    const std::string why = rule(v);
    if (!why.empty()) fail(key, "expected " + why + ", got " + describe(n));
  }
  return v;
}

template <class T>
T ConfigNode::get(const std::string& key, const T& fallback, const Rule<T>& rule) const {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  return convert<T>(n, key, rule);
}

template <class T>
T ConfigNode::required(const std::string& key, const Rule<T>& rule) const {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull())
    fail(key, std::string("required key is missing (expected ") + type_name<T>() + ")");
  return convert<T>(n, key, rule);
}

ConfigNode ConfigNode::child(const std::string& key, bool must_exist) const {
  YAML::Node n = lookup(key);
  const std::string sub = key_path(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (must_exist) fail(key, "required section is missing (expected a map)");
    doc_->known[sub];
    return ConfigNode(doc_, std::make_unique<YAML::Node>(YAML::NodeType::Map), sub);
  }
  if (!n.IsMap()) fail(key, "expected a map of keys, got " + describe(n));
  doc_->known[sub];
  return ConfigNode(doc_, std::make_unique<YAML::Node>(n), sub);
}

std::vector<ConfigNode> ConfigNode::list(const std::string& key) const {
  const YAML::Node n = lookup(key);
  std::vector<ConfigNode> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) fail(key, "expected a list, got " + describe(n));
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string sub = key_path(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap())
      throw ConfigError(doc_->origin + ": key '" + sub + "': expected a map, got " + describe(n[i]));
    doc_->known[sub];
    out.push_back(ConfigNode(doc_, std::make_unique<YAML::Node>(n[i]), sub));
  }
  return out;
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : *node_) {
    out.push_back(kv.first.as<std::string>());
    doc_->known[path_].insert(out.back());
  }
  return out;
}

void ConfigNode::finish() const { check_unknown(*doc_, doc_->root, ""); }

#define GUST_CONFIG_INSTANTIATE(T)                                                     \
  template T ConfigNode::get<T>(const std::string&, const T&, const Rule<T>&) const; \
  template T ConfigNode::required<T>(const std::string&, const Rule<T>&) const;
GUST_CONFIG_INSTANTIATE(bool)
GUST_CONFIG_INSTANTIATE(int)
GUST_CONFIG_INSTANTIATE(int64_t)
GUST_CONFIG_INSTANTIATE(uint32_t)
GUST_CONFIG_INSTANTIATE(double)
GUST_CONFIG_INSTANTIATE(std::string)
GUST_CONFIG_INSTANTIATE(Eigen::Vector3d)
GUST_CONFIG_INSTANTIATE(std::vector<double>)
GUST_CONFIG_INSTANTIATE(std::vector<std::string>)
#undef GUST_CONFIG_INSTANTIATE

}  // namespace gust
