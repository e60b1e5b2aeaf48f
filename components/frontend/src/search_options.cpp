#include "gust/frontend/search_options.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <utility>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::frontend {

namespace {
using validate::num;
using validate::in;

struct Issue {
  std::string key;
  std::string message;  // "<value>: must be <rule>"
};


Issue issue(const std::string& key, double value, const std::string& rule) {
  return {key, num(value) + ": must be " + rule};
}

bool open_low(double v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; }

std::optional<Issue> first_issue(const SearchOptions& o) {
  if (!open_low(o.max_acc, 0.0, 30.0)) return issue("max_acc", o.max_acc, "in (0, 30] m/s^2");
  if (!open_low(o.max_vel, 0.0, 20.0)) return issue("max_vel", o.max_vel, "in (0, 20] m/s");
  if (o.input_levels.size() < 2 || o.input_levels.size() > 15)
    return issue("input_levels", static_cast<double>(o.input_levels.size()),
                 "a list of 2 to 15 levels (size)");
  for (size_t i = 0; i < o.input_levels.size(); ++i) {
    const double l = o.input_levels[i];
    if (!(std::isfinite(l) && std::abs(l) <= o.max_acc + 1e-12))
      return issue("input_levels", l, "within +-max_acc (" + num(o.max_acc) + ") m/s^2");
    for (size_t j = 0; j < i; ++j)
      if (std::abs(o.input_levels[j] - l) < 1e-9) return issue("input_levels", l, "distinct");
  }
  if (!open_low(o.tau, 0.0, 5.0)) return issue("tau", o.tau, "in (0, 5] s");
  if (o.init_durations < 1 || o.init_durations > 64)
    return issue("init_durations", o.init_durations, "in [1, 64]");
  if (!(std::isfinite(o.time_weight) && o.time_weight > 0))
    return issue("time_weight", o.time_weight, "> 0");
  if (!(std::isfinite(o.heuristic_weight) && o.heuristic_weight >= 1.0))
    return issue("heuristic_weight", o.heuristic_weight, ">= 1");
  if (!(std::isfinite(o.horizon) && o.horizon > 0)) return issue("horizon", o.horizon, "> 0 m");
  if (!in(o.position_resolution, 0.01, 2.0))
    return issue("position_resolution", o.position_resolution, "in [0.01, 2] m");
  if (!(std::isfinite(o.velocity_resolution) &&
        (o.velocity_resolution == 0.0 || o.velocity_resolution >= o.max_vel / 15.0)))
    return issue("velocity_resolution", o.velocity_resolution,
                 "0 (position-only hashing) or >= max_vel / 15 (" + num(o.max_vel / 15.0) +
                     ") m/s");
  if (o.collision_substeps < 1 || o.collision_substeps > 200)
    return issue("collision_substeps", o.collision_substeps, "in [1, 200]");
  if (!in(o.inflation_radius, 0.0, 5.0))
    return issue("inflation_radius", o.inflation_radius, "in [0, 5] m");
  if (!(std::isfinite(o.shot_distance) && o.shot_distance > 0))
    return issue("shot_distance", o.shot_distance, "> 0 m");
  if (!in(o.goal_search_radius, 0.0, 3.0))
    return issue("goal_search_radius", o.goal_search_radius, "in [0, 3] m");
  if (!(std::isfinite(o.yaw_min_speed) && o.yaw_min_speed >= 0))
    return issue("yaw_min_speed", o.yaw_min_speed, ">= 0 m/s");
  if (!(std::isfinite(o.time_budget_ms) && o.time_budget_ms > 0))
    return issue("time_budget_ms", o.time_budget_ms, "> 0 ms");
  if (o.max_expansions < 1) return issue("max_expansions", o.max_expansions, ">= 1");
  if (o.guide_after_expansions < 0)
    return issue("guide_after_expansions", o.guide_after_expansions, ">= 0 (0: off)");
  if (!(std::isfinite(o.guide_weight) && o.guide_weight > 0))
    return issue("guide_weight", o.guide_weight, "> 0");
  return std::nullopt;
}

}  // namespace

std::string SearchOptions::validate() const {
  const auto bad = first_issue(*this);
  return bad ? bad->key + " = " + bad->message : std::string();
}

SearchOptions SearchOptions::load(const ConfigNode& node) {
  SearchOptions o;
  o.input_levels = node.get<std::vector<double>>("input_levels", o.input_levels);
  o.force_balance_level = node.get<bool>("force_balance_level", o.force_balance_level);
  o.tau = node.get<double>("tau", o.tau);
  o.init_durations = node.get<int>("init_durations", o.init_durations);
  o.max_vel = node.get<double>("max_vel", o.max_vel);
  o.max_acc = node.get<double>("max_acc", o.max_acc);
  o.time_weight = node.get<double>("time_weight", o.time_weight);
  o.heuristic_weight = node.get<double>("heuristic_weight", o.heuristic_weight);
  o.horizon = node.get<double>("horizon", o.horizon);
  o.position_resolution = node.get<double>("position_resolution", o.position_resolution);
  o.velocity_resolution = node.get<double>("velocity_resolution", o.velocity_resolution);
  o.collision_substeps = node.get<int>("collision_substeps", o.collision_substeps);
  o.inflation_radius = node.get<double>("inflation_radius", o.inflation_radius);
  o.shot_distance = node.get<double>("shot_distance", o.shot_distance);
  o.goal_search_radius = node.get<double>("goal_search_radius", o.goal_search_radius);
  o.yaw_min_speed = node.get<double>("yaw_min_speed", o.yaw_min_speed);
  o.time_budget_ms = node.get<double>("time_budget_ms", o.time_budget_ms);
  o.max_expansions = node.get<int>("max_expansions", o.max_expansions);
  o.guide_after_expansions = node.get<int>("guide_after_expansions", o.guide_after_expansions);
  o.guide_weight = node.get<double>("guide_weight", o.guide_weight);
  if (const auto bad = first_issue(o)) node.fail(bad->key, bad->message);
  return o;
}

}  // namespace gust::frontend
