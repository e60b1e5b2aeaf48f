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
    {FaultKind::kLoss, "loss"},                    {FaultKind::kDelay, "delay"},
    {FaultKind::kFreeze, "freeze"},                {FaultKind::kRestart, "restart"},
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
    const bool network = f.kind == FaultKind::kLoss || f.kind == FaultKind::kDelay;
    const bool process = f.kind == FaultKind::kFreeze || f.kind == FaultKind::kRestart;
    if (f.kind == FaultKind::kFreeze) f.duration_s = 2.0;
    if (f.kind == FaultKind::kRestart) f.duration_s = 0.5;
    f.duration_s = n.get<double>("duration_s", f.duration_s, positive());
    f.rate_hz = n.get<double>("rate_hz", f.rate_hz, in_range(0.0, 1000.0));
    // Keys of another kind are mistakes, not options to ignore.
    auto only_for = [&](const char* key, bool allowed, const char* kinds) {
      if (!allowed && n.has(key)) n.fail(key, std::string("applies to ") + kinds + " faults only, not " + kind);
    };
    only_for("topic", network, "loss and delay");
    only_for("probability", f.kind == FaultKind::kLoss, "loss");
    only_for("delay_s", f.kind == FaultKind::kDelay, "delay");
    only_for("component", process, "freeze and restart");
    only_for("rate_hz", !network && !process, "publishing");
    if (network) {
      f.topic = n.get<std::string>("topic", f.topic);
      if (f.topic.empty()) n.fail("topic", "must name a topic, or '*' for every sensor-class topic");
    }
    if (f.kind == FaultKind::kDelay && f.topic == "*") n.fail("topic", "a delay needs one topic, not '*'");
    f.probability = n.get<double>("probability", f.probability, in_range(1e-9, 1.0));
    f.delay_s = n.get<double>("delay_s", f.delay_s, in_range(1e-6, 2.0));
    if (process) f.component = n.required<std::string>("component", one_of(faultable_components()));
    out.push_back(f);
  }
  root.finish();
  if (out.empty()) root.fail("faults", "must list at least one fault");
  return out;
}
}  // namespace

const std::vector<std::string>& faultable_components() {
  static const std::vector<std::string> names = {"force_estimator", "mapping", "frontend", "corridor", "nmpc"};
  return names;
}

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
