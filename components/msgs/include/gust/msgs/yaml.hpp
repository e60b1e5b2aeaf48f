// YAML text <-> messages, generic over the field lists of reflect.hpp.
// Output is block YAML; sequences of scalars are written in flow style and elided past
// max_items (a depth cloud is 57,600 floats). Input accepts any subset of the fields
// (absent ones keep their value); an unknown field or a wrong type is an error naming
// the field path.
#pragma once

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "gust/core/config.hpp"
#include "gust/msgs/reflect.hpp"

namespace gust::msgs {

namespace yaml_detail {

template <class F>
std::string format_float(F v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[32];  // shortest text that reads back to the same double
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

inline std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

template <class T>
std::string scalar(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_enum_v<T>) {
    return enum_name(v);
  } else if constexpr (std::is_floating_point_v<T>) {
    return format_float(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return quote(v);
  } else if constexpr (std::is_unsigned_v<T>) {
    return std::to_string(static_cast<unsigned long long>(v));
  } else {
    return std::to_string(static_cast<long long>(v));
  }
}

template <class T>
void emit(const T& v, int indent, int max_items, std::string* out);

template <class Seq>
void emit_sequence(const Seq& seq, int indent, int max_items, std::string* out) {
  using E = std::decay_t<decltype(*seq.begin())>;
  if (seq.size() == 0) {
    *out += " []\n";
    return;
  }
  const size_t shown = max_items < 0 ? seq.size() : std::min<size_t>(seq.size(), static_cast<size_t>(max_items));
  if constexpr (is_scalar_v<E>) {
    *out += " [";
    for (size_t i = 0; i < shown; ++i) *out += (i ? ", " : "") + scalar(seq[i]);
    if (shown < seq.size()) *out += ", ...";
    *out += "]";
    if (shown < seq.size()) *out += "  # " + std::to_string(seq.size()) + " items";
    *out += "\n";
  } else {
    *out += "\n";
    const std::string pad(static_cast<size_t>(indent), ' ');
    for (size_t i = 0; i < shown; ++i) {
      *out += pad + "-";
      std::string item;
      emit(seq[i], indent + 2, max_items, &item);
      // The first line of the item goes after the dash.
      item.erase(0, item.find_first_not_of(' '));
      *out += " " + item;
    }
    if (shown < seq.size())
      *out += pad + "# ... " + std::to_string(seq.size() - shown) + " more of " + std::to_string(seq.size()) + "\n";
  }
}

template <class T>
void emit(const T& v, int indent, int max_items, std::string* out) {
  const std::string pad(static_cast<size_t>(indent), ' ');
  for_each_field(v, [&](const char* name, const auto& f) {
    using F = std::decay_t<decltype(f)>;
    *out += pad + name + ":";
    if constexpr (is_scalar_v<F>) {
      *out += " " + scalar(f) + "\n";
    } else if constexpr (is_vector<F>::value || is_std_array<F>::value) {
      emit_sequence(f, indent + 2, max_items, out);
    } else {
      *out += "\n";
      emit(f, indent + 2, max_items, out);
    }
  });
}

template <class T>
bool decode(const YAML::Node& n, const std::string& path, T* out, std::string* error);

template <class T>
bool decode_scalar(const YAML::Node& n, const std::string& path, T* out, std::string* error) {
  if (!n.IsScalar()) {
    *error = "field '" + path + "': expected a scalar";
    return false;
  }
  if constexpr (std::is_enum_v<T>) {
    const auto& names = EnumNames<T>::names;
    for (size_t i = 0; i < names.size(); ++i)
      if (n.Scalar() == names[i]) {
        *out = static_cast<T>(i);
        return true;
      }
    std::string allowed;
    for (const char* nm : names) allowed += (allowed.empty() ? "" : ", ") + std::string(nm);
    *error = "field '" + path + "': '" + n.Scalar() + "' is not one of " + allowed;
    return false;
  } else {
    try {
      if constexpr (std::is_same_v<T, uint8_t> || std::is_same_v<T, int8_t>) {
        const int v = n.as<int>();
        if (v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max()) throw YAML::Exception({}, "range");
        *out = static_cast<T>(v);
      } else {
        *out = n.as<T>();
      }
    } catch (const YAML::Exception&) {
      *error = "field '" + path + "': cannot read '" + n.Scalar() + "' as the field's type";
      return false;
    }
    return true;
  }
}

template <class T>
bool decode(const YAML::Node& n, const std::string& path, T* out, std::string* error) {
  if constexpr (is_scalar_v<T>) {
    return decode_scalar(n, path, out, error);
  } else if constexpr (is_vector<T>::value || is_std_array<T>::value) {
    if (!n.IsSequence()) {
      *error = "field '" + path + "': expected a list";
      return false;
    }
    if constexpr (is_vector<T>::value) {
      out->resize(n.size());
    } else if (n.size() != out->size()) {
      *error = "field '" + path + "': expected exactly " + std::to_string(out->size()) + " items, got " +
               std::to_string(n.size());
      return false;
    }
    for (size_t i = 0; i < n.size(); ++i)
      if (!decode(n[i], path + "[" + std::to_string(i) + "]", &(*out)[i], error)) return false;
    return true;
  } else {
    if (!n.IsMap()) {
      *error = "field '" + (path.empty() ? std::string("<message>") : path) + "': expected a map of fields";
      return false;
    }
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      const std::string sub = path.empty() ? key : path + "." + key;
      bool found = false;
      bool ok = true;
      std::string names;
      for_each_field(*out, [&](const char* name, auto&& f) {
        names += (names.empty() ? "" : ", ") + std::string(name);
        if (found || key != name) return;
        found = true;
        ok = decode(kv.second, sub, &f, error);
      });
      if (!found) {
        *error = "unknown field '" + sub + "' (fields here: " + names + ")";
        return false;
      }
      if (!ok) return false;
    }
    return true;
  }
}

}  // namespace yaml_detail

template <class T>
std::string to_yaml(const T& msg, int max_items = 16) {
  std::string out;
  yaml_detail::emit(msg, 0, max_items, &out);
  return out;
}

template <class T>
bool from_yaml(const std::string& text, T* msg, std::string* error) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    *error = "YAML syntax error: " + e.msg;
    return false;
  }
  if (const std::string dup = find_duplicate_key(n); !dup.empty()) {
    *error = dup;
    return false;
  }
  if (n.IsNull()) return true;
  return yaml_detail::decode(n, "", msg, error);
}

}  // namespace gust::msgs
