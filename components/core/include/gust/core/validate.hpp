// Helpers for the configs' validate(): one rejected field, numbers in messages, and the
// range rules every component uses. Each config's validate() names the key, the value
// and the rule ("max_range = -1: must be > 0"), as Ceres' IsValid does.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace gust {

// A rejected field: the dotted YAML key and "value must be rule".
struct ConfigIssue {
  std::string key;      // e.g. "weights.rate"
  std::string message;  // e.g. "-1 must be >= 0"
};

namespace validate {

// A number as a message shows it (shortest form: 0.05, 1e-06, 30).
inline std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
inline ConfigIssue issue(const std::string& key, double value, const std::string& rule) {
  return {key, num(value) + " must be " + rule};
}
inline bool in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }
inline bool in_open_lo(double v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; }
inline bool pos(double v) { return std::isfinite(v) && v > 0; }
inline bool nonneg(double v) { return std::isfinite(v) && v >= 0; }

}  // namespace validate
}  // namespace gust
