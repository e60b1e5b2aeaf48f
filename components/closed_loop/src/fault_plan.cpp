#include "gust/closed_loop/fault_plan.hpp"

#include <set>

#include "gust/core/config.hpp"

namespace gust::closed_loop {

namespace {
struct KindName {
  FaultKind kind;
  const char* name;
};
constexpr KindName kKinds[] = {
    {FaultKind::kRogueSetpoint, "rogue_setpoint"}, {FaultKind::kForceOutlier, "force_outlier"},
    {FaultKind::kStrayCorridor, "stray_corridor"}, {FaultKind::kBadCorridor, "bad_corridor"},
    {FaultKind::kBadOdometry, "bad_odometry"},     {FaultKind::kStaleOdometry, "stale_odometry"},
};

std::vector<FaultSpec> load(ConfigNode root) {
  std::vector<std::string> names;
  for (const auto& k : kKinds) names.emplace_back(k.name);
  std::vector<FaultSpec> out;
  std::set<std::string> seen;
  for (const ConfigNode& n : root.list("faults")) {
    FaultSpec f;
    f.name = n.required<std::string>("name");
    if (!seen.insert(f.name).second) n.fail("name", "'" + f.name + "' is used twice");
    const std::string kind = n.required<std::string>("kind", one_of(names));
    for (const auto& k : kKinds)
      if (kind == k.name) f.kind = k.kind;
    f.start_s = n.get<double>("start_s", f.start_s, non_negative());
    f.duration_s = n.get<double>("duration_s", f.duration_s, positive());
    f.rate_hz = n.get<double>("rate_hz", f.rate_hz, in_range(0.0, 1000.0));
    out.push_back(f);
  }
  root.finish();
  if (out.empty()) root.fail("faults", "must list at least one fault");
  return out;
}
}  // namespace

const char* to_string(FaultKind k) {
  for (const auto& e : kKinds)
    if (e.kind == k) return e.name;
  return "unknown";
}

std::vector<FaultSpec> load_fault_plan(const std::string& file) { return load(ConfigNode::load_file(file)); }

std::vector<FaultSpec> load_fault_plan_string(const std::string& yaml, const std::string& origin) {
  return load(ConfigNode::load_string(yaml, origin));
}

}  // namespace gust::closed_loop
