// Messages as flat columns (CSV export) and as JSON, generic over the field lists of
// reflect.hpp. Nested structs become dotted column names ("position.x"); fixed arrays
// become one column per item ("covariance[3]"); variable sequences are one column
// holding a JSON array; strings and enum names are raw text. JSON has no NaN/inf:
// they are written as null.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "gust/core/bus.hpp"
#include "gust/msgs/yaml.hpp"

namespace gust::msgs {

namespace flat_detail {

// Appends (no temporaries: GCC 12 reports false -Wrestrict overlaps on string
// concatenation chains once these are inlined).
template <class T>
void append_scalar(const T& v, std::string* out) {
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isfinite(v)) out->append(yaml_detail::format_float(v));
    else out->append("null");
  } else if constexpr (std::is_enum_v<T> || std::is_same_v<T, std::string>) {
    const char* text;
    if constexpr (std::is_enum_v<T>) text = enum_name(v);
    else text = v.c_str();
    out->push_back('"');
    for (const char* c = text; *c; ++c) {
      if (*c == '\n') {
        out->append("\\n");
        continue;
      }
      if (*c == '"' || *c == '\\') out->push_back('\\');
      out->push_back(*c);
    }
    out->push_back('"');
  } else {
    out->append(yaml_detail::scalar(v));
  }
}

template <class T>
std::string json_scalar(const T& v) {
  std::string s;
  append_scalar(v, &s);
  return s;
}

template <class T>
void json(const T& v, std::string* out);

template <class Seq>
void json_seq(const Seq& s, std::string* out) {
  using E = std::decay_t<decltype(*s.begin())>;
  *out += "[";
  bool first = true;
  for (const auto& e : s) {
    if (!first) *out += ",";
    first = false;
    if constexpr (is_scalar_v<E>) append_scalar(e, out);
    else json(e, out);
  }
  *out += "]";
}

template <class T>
void json(const T& v, std::string* out) {
  *out += "{";
  bool first = true;
  for_each_field(v, [&](const char* name, const auto& f) {
    using F = std::decay_t<decltype(f)>;
    if (!first) *out += ",";
    first = false;
    out->push_back('"');
    out->append(name);
    out->append("\":");
    if constexpr (is_scalar_v<F>) append_scalar(f, out);
    else if constexpr (is_vector<F>::value || is_std_array<F>::value) json_seq(f, out);
    else json(f, out);
  });
  *out += "}";
}

template <class T>
void columns(const T& v, const std::string& prefix, std::vector<std::pair<std::string, std::string>>* out) {
  for_each_field(v, [&](const char* name, const auto& f) {
    using F = std::decay_t<decltype(f)>;
    const std::string key = prefix + name;
    if constexpr (std::is_same_v<F, std::string>) {
      out->emplace_back(key, f);  // raw text: the CSV writer quotes when needed
    } else if constexpr (std::is_enum_v<F>) {
      out->emplace_back(key, enum_name(f));
    } else if constexpr (is_scalar_v<F>) {
      out->emplace_back(key, json_scalar(f));
    } else if constexpr (is_std_array<F>::value) {
      using E = std::decay_t<decltype(f[0])>;
      for (size_t i = 0; i < f.size(); ++i) {
        if constexpr (is_scalar_v<E>) out->emplace_back(key + "[" + std::to_string(i) + "]", json_scalar(f[i]));
        else columns(f[i], key + "[" + std::to_string(i) + "].", out);
      }
    } else if constexpr (is_vector<F>::value) {
      std::string s;
      json_seq(f, &s);
      out->emplace_back(key, s);
    } else {
      columns(f, key + ".", out);
    }
  });
}

}  // namespace flat_detail

template <class T>
std::string to_json(const T& v) {
  std::string out;
  flat_detail::json(v, &out);
  return out;
}

template <class T>
std::vector<std::pair<std::string, std::string>> to_columns(const T& v) {
  std::vector<std::pair<std::string, std::string>> out;
  flat_detail::columns(v, "", &out);
  return out;
}

// Type-erased forms for tools (gust_bag export); false when `type` is not a Gust type.
bool to_json(const MessageType& type, const void* msg, std::string* out);
bool to_columns(const MessageType& type, const void* msg, std::vector<std::pair<std::string, std::string>>* out);

}  // namespace gust::msgs
