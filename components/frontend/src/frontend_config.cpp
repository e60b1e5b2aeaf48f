#include "gust/frontend/frontend_config.hpp"

#include <cmath>
#include <sstream>

#include "gust/core/config.hpp"

namespace gust::frontend {

namespace {
std::string dt_issue(double dt) {
  if (std::isfinite(dt) && dt >= 0.005 && dt <= 0.5) return "";
  std::ostringstream s;
  s << dt << ": must be in [0.005, 0.5] s";
  return s.str();
}
}  // namespace

std::string FrontendConfig::validate() const {
  if (const std::string bad = dt_issue(reference_dt); !bad.empty()) return "reference_dt = " + bad;
  if (const std::string bad = search.validate(); !bad.empty()) return "search." + bad;
  if (const std::string bad = replan.validate(); !bad.empty()) return "replan." + bad;
  return "";
}

FrontendConfig FrontendConfig::load(const ConfigNode& root) {
  FrontendConfig c;
  c.reference_dt = root.get<double>("reference_dt", c.reference_dt);
  if (const std::string bad = dt_issue(c.reference_dt); !bad.empty()) root.fail("reference_dt", bad);
  c.search = SearchOptions::load(root.child("search"));
  c.replan = ReplanOptions::load(root.child("replan"));
  return c;
}

FrontendConfig FrontendConfig::load_file(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  FrontendConfig c = load(root);
  root.finish();
  return c;
}

FrontendConfig FrontendConfig::load_string(const std::string& yaml, const std::string& origin) {
  const ConfigNode root = ConfigNode::load_string(yaml, origin);
  FrontendConfig c = load(root);
  root.finish();
  return c;
}

}  // namespace gust::frontend
