#include <gtest/gtest.h>

#include <cmath>

#include "gust/core/config.hpp"
#include "gust/frontend/search_options.hpp"

namespace gust::frontend {
namespace {

std::string load_error(const std::string& yaml) {
  try {
    const ConfigNode root = ConfigNode::load_string(yaml, "frontend.yaml");
    SearchOptions::load(root.child("search"));
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SearchOptions, DefaultsAreTheReleasedValuesAndValid) {
  const SearchOptions o;
  EXPECT_EQ(o.validate(), "");
  EXPECT_EQ(o.input_levels, (std::vector<double>{-3, -1.5, 0, 1.5, 3}));
  EXPECT_DOUBLE_EQ(o.tau, 0.5);
  EXPECT_EQ(o.init_durations, 8);
  EXPECT_DOUBLE_EQ(o.max_vel, 2.0);
  EXPECT_DOUBLE_EQ(o.max_acc, 3.0);
  EXPECT_DOUBLE_EQ(o.time_weight, 10.0);
  EXPECT_DOUBLE_EQ(o.heuristic_weight, 5.0);
  EXPECT_DOUBLE_EQ(o.horizon, 7.5);
  EXPECT_DOUBLE_EQ(o.position_resolution, 0.1);
  EXPECT_EQ(o.collision_substeps, 15);
  EXPECT_EQ(o.guide_after_expansions, 100);
  EXPECT_DOUBLE_EQ(o.guide_weight, 4.0);
}

TEST(SearchOptions, ValidateNamesTheFieldTheValueAndTheRule) {
  SearchOptions o;
  o.tau = -1;
  EXPECT_EQ(o.validate(), "tau = -1: must be in (0, 5] s");
  o = SearchOptions{};
  o.input_levels = {-3, 4};
  EXPECT_EQ(o.validate(), "input_levels = 4: must be within +-max_acc (3) m/s^2");
  o = SearchOptions{};
  o.input_levels = {1, 1, 2};
  EXPECT_EQ(o.validate(), "input_levels = 1: must be distinct");
  o = SearchOptions{};
  o.heuristic_weight = 0.5;
  EXPECT_EQ(o.validate(), "heuristic_weight = 0.5: must be >= 1");
  o = SearchOptions{};
  o.velocity_resolution = 0.05;
  EXPECT_NE(o.validate().find("velocity_resolution = 0.05"), std::string::npos);
  o = SearchOptions{};
  o.horizon = std::nan("");
  EXPECT_EQ(o.validate(), "horizon = nan: must be > 0 m");
  o = SearchOptions{};
  o.max_expansions = 0;
  EXPECT_EQ(o.validate(), "max_expansions = 0: must be >= 1");
  o = SearchOptions{};
  o.guide_after_expansions = -1;
  EXPECT_EQ(o.validate(), "guide_after_expansions = -1: must be >= 0 (0: off)");
  o = SearchOptions{};
  o.guide_weight = 0;
  EXPECT_EQ(o.validate(), "guide_weight = 0: must be > 0");
}

TEST(SearchOptions, LoadsStrictlyFromYaml) {
  const ConfigNode root = ConfigNode::load_string(
      "search:\n  tau: 0.4\n  input_levels: [-2, 0, 2]\n  horizon: 6.0\n"
      "  force_balance_level: false\n  max_expansions: 500\n  guide_after_expansions: 0\n"
      "  guide_weight: 2.5\n",
      "frontend.yaml");
  const SearchOptions o = SearchOptions::load(root.child("search"));
  root.finish();
  EXPECT_DOUBLE_EQ(o.tau, 0.4);
  EXPECT_EQ(o.input_levels, (std::vector<double>{-2, 0, 2}));
  EXPECT_DOUBLE_EQ(o.horizon, 6.0);
  EXPECT_FALSE(o.force_balance_level);
  EXPECT_EQ(o.max_expansions, 500);
  EXPECT_EQ(o.guide_after_expansions, 0);
  EXPECT_DOUBLE_EQ(o.guide_weight, 2.5);
  EXPECT_DOUBLE_EQ(o.max_vel, 2.0);  // untouched keys keep their defaults
}

TEST(SearchOptions, LoadRejectsBadValuesAndUnknownKeys) {
  EXPECT_NE(load_error("search:\n  tau: 7\n").find("key 'search.tau': 7: must be in (0, 5] s"),
            std::string::npos)
      << load_error("search:\n  tau: 7\n");
  const std::string unknown = load_error("search:\n  horizon_m: 7\n");
  EXPECT_NE(unknown.find("horizon_m"), std::string::npos) << unknown;
  const std::string type = load_error("search:\n  max_expansions: lots\n");
  EXPECT_NE(type.find("search.max_expansions"), std::string::npos) << type;
  EXPECT_EQ(load_error("search:\n  max_acc: 4\n"), "");
}

}  // namespace
}  // namespace gust::frontend
