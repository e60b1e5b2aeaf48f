#include <gtest/gtest.h>

#include "gust/core/config.hpp"
#include "gust/mapping/map_builder.hpp"
#include "gust/mapping/map_builder_config.hpp"
#include "gust/mapping/occupancy_view.hpp"

namespace gust::mapping {
namespace {

std::string load_error(const std::string& yaml) {
  try {
    auto root = ConfigNode::load_string(yaml, "mapping.yaml");
    MapBuilderConfig::load(root);
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(MapBuilderConfig, DefaultsAreDocumentedValuesAndValid) {
  auto root = ConfigNode::load_string("{}", "mapping.yaml");
  const MapBuilderConfig c = MapBuilderConfig::load(root);
  EXPECT_DOUBLE_EQ(c.resolution, 0.1);
  EXPECT_DOUBLE_EQ(c.min_range, 0.1);
  EXPECT_DOUBLE_EQ(c.max_range, 6.0);
  EXPECT_DOUBLE_EQ(c.max_clearing_range, 6.0);
  EXPECT_DOUBLE_EQ(c.filter_leaf(), 0.1);
  EXPECT_DOUBLE_EQ(c.prob_hit, 0.7);
  EXPECT_DOUBLE_EQ(c.prob_miss, 0.4);
  EXPECT_DOUBLE_EQ(c.clamp_min, 0.12);
  EXPECT_DOUBLE_EQ(c.clamp_max, 0.97);
  EXPECT_EQ(c.window_half_extent, Eigen::Vector3d(6, 6, 3));
  EXPECT_TRUE(c.prune_outside_window);
  EXPECT_FALSE(c.validate().has_value());
  EXPECT_FALSE(MapBuilderConfig{}.validate().has_value());
}

TEST(MapBuilderConfig, ReadsKeysAndLeafFollowsResolution) {
  auto root = ConfigNode::load_string(
      "resolution: 0.2\nmax_range: 5\nwindow_half_extent: [4, 4, 2]\nprune_outside_window: false\n",
      "mapping.yaml");
  const MapBuilderConfig c = MapBuilderConfig::load(root);
  EXPECT_NO_THROW(root.finish());
  EXPECT_DOUBLE_EQ(c.resolution, 0.2);
  EXPECT_DOUBLE_EQ(c.filter_leaf(), 0.2);         // absent leaf = resolution
  EXPECT_DOUBLE_EQ(c.max_clearing_range, 5.0);    // absent = max_range
  EXPECT_EQ(c.window_half_extent, Eigen::Vector3d(4, 4, 2));
  EXPECT_FALSE(c.prune_outside_window);
}

TEST(MapBuilderConfig, BadValuesAreRejectedNamingKeyValueAndRule) {
  struct Case {
    const char* yaml;
    const char* key;
    const char* text;
  };
  const Case cases[] = {
      {"resolution: 0.001", "'resolution'", "in [0.01, 2]"},
      {"resolution: -1", "'resolution'", "> 0"},
      {"min_range: 2\nmax_range: 1", "'max_range'", "> min_range (2)"},
      {"max_clearing_range: 7", "'max_clearing_range'", "in (0, max_range]"},
      {"prob_hit: 0.4", "'prob_hit'", "0.4 must be in (0.5, 1)"},
      {"prob_miss: 0.6", "'prob_miss'", "in (0, 0.5)"},
      {"clamp_min: 0.6", "'clamp_min'", "in (0, 0.5)"},
      {"clamp_max: 1.0", "'clamp_max'", "in (0.5, 1)"},
      {"occupied_threshold: 0.99", "'occupied_threshold'", "in (clamp_min, clamp_max)"},
      {"window_half_extent: [6, 6, -1]", "'window_half_extent'", "components >= 0"},
      {"window_half_extent: [6, 6, 0.01]", "'window_half_extent'", "in [resolution, 100]"},
      {"voxel_filter_leaf: 1.0", "'voxel_filter_leaf'", "<= 4 x resolution"},
      {"absurd_range: 3", "'absurd_range'", ">= max_range"},
      {"max_points: 0", "'max_points'", "an integer > 0"},
      {"prune_outside_window: maybe", "'prune_outside_window'", "boolean"},
      {"resolutoin: 0.1", "'resolutoin'", "allowed here"},
  };
  for (const Case& c : cases) {
    const std::string e = load_error(c.yaml);
    EXPECT_NE(e.find("mapping.yaml"), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.key), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.text), std::string::npos) << c.yaml << " -> " << e;
  }
}

TEST(MapBuilderConfig, ValidateNamesFieldAndBuilderRefusesInvalidConfig) {
  MapBuilderConfig c;
  c.max_range = 0.05;
  const auto bad = c.validate();
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->key, "max_range");
  EXPECT_NE(bad->message.find("0.05"), std::string::npos) << bad->message;
  EXPECT_THROW(MapBuilder{c}, std::invalid_argument);
  c = {};
  c.prob_hit = std::nan("");
  ASSERT_TRUE(c.validate().has_value());
  EXPECT_EQ(c.validate()->key, "prob_hit");
}

TEST(OccupancyPolicy, LoadsAndRejectsUnknownValues) {
  auto root = ConfigNode::load_string("unknown_in_window: occupied\n", "corridor.yaml");
  const OccupancyPolicy p = OccupancyPolicy::load(root);
  EXPECT_EQ(p.unknown_in_window, UnknownPolicy::kOccupied);
  EXPECT_EQ(p.outside_window, UnknownPolicy::kOccupied);  // default
  const OccupancyPolicy d;
  EXPECT_EQ(d.unknown_in_window, UnknownPolicy::kFree);
  EXPECT_DOUBLE_EQ(p.hidden_depth, 0.0);  // default: off
  auto near = ConfigNode::load_string("hidden_depth: 0.25\n", "frontend.yaml");
  EXPECT_DOUBLE_EQ(OccupancyPolicy::load(near).hidden_depth, 0.25);
  // Absent keys keep the caller's defaults.
  const OccupancyPolicy defaults{UnknownPolicy::kOccupied, UnknownPolicy::kFree, 0.4};
  auto empty = ConfigNode::load_string("{}\n", "frontend.yaml");
  const OccupancyPolicy kept = OccupancyPolicy::load(empty, defaults);
  EXPECT_EQ(kept.unknown_in_window, UnknownPolicy::kOccupied);
  EXPECT_EQ(kept.outside_window, UnknownPolicy::kFree);
  EXPECT_DOUBLE_EQ(kept.hidden_depth, 0.4);
  for (const char* v : {"-0.1", "2.5", ".nan"}) {
    auto wrong = ConfigNode::load_string(std::string("hidden_depth: ") + v + "\n", "frontend.yaml");
    try {
      OccupancyPolicy::load(wrong);
      FAIL() << "accepted " << v;
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("hidden_depth"), std::string::npos) << m;
      EXPECT_NE(m.find(std::string(v) == ".nan" ? "finite" : "[0, 2] m"), std::string::npos) << m;
    }
  }
  auto bad = ConfigNode::load_string("outside_window: maybe\n", "corridor.yaml");
  try {
    OccupancyPolicy::load(bad);
    FAIL() << "accepted 'maybe'";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'outside_window'"), std::string::npos) << m;
    EXPECT_NE(m.find("one of: free, occupied"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace gust::mapping
