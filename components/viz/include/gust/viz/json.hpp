// A minimal streaming JSON writer for the viewer's updates and the report: objects,
// arrays, strings (escaped), numbers with a fixed number of significant digits (non-finite
// numbers become null, so the page never sees NaN). Commas are inserted automatically.
//
//   JsonWriter w;
//   w.begin_object().key("type").value("pose").key("p").vec3(p).end_object();
//   std::string text = w.str();
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gust::viz {

class JsonWriter {
 public:
  // `digits`: significant digits of every number written with value(double) / vec3.
  explicit JsonWriter(int digits = 6);

  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  // Inside an object: the next value's key.
  JsonWriter& key(std::string_view k);
  JsonWriter& value(double v);
  JsonWriter& value(int64_t v);
  JsonWriter& value(uint64_t v);
  JsonWriter& value(int v) { return value(static_cast<int64_t>(v)); }
  JsonWriter& value(unsigned v) { return value(static_cast<uint64_t>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view v);
  JsonWriter& value(const char* v) { return value(std::string_view(v)); }
  JsonWriter& null();
  // [x, y, z] with value(double) formatting.
  JsonWriter& vec3(const Eigen::Vector3d& v);
  // A flat array of numbers.
  JsonWriter& numbers(const std::vector<double>& v);
  // Inserts already-encoded JSON as one value (trusted, from another JsonWriter).
  JsonWriter& raw(std::string_view json);

  // The text so far; complete once every begin_* has its end_*.
  const std::string& str() const { return out_; }
  std::string take() { return std::move(out_); }
  // Nesting depth still open (0 when complete).
  size_t depth() const { return first_.size(); }

 private:
  void separate();
  std::string out_;
  std::vector<bool> first_;  // per open container: no element yet
  bool after_key_ = false;
  int digits_;
};

// `s` quoted and escaped as a JSON string (control characters as \uXXXX).
std::string json_quote(std::string_view s);
// `v` with `digits` significant digits, shortest form ("1.5", "-0.001", "1e+20"); "null"
// when not finite.
std::string json_number(double v, int digits = 6);

}  // namespace gust::viz
