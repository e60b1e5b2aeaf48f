#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "gust/core/config.hpp"
#include "gust/corridor/corridor_builder.hpp"
#include "gust/corridor/polytope_builder.hpp"
#include "gust/corridor/polytope_options.hpp"

namespace gust::corridor {
namespace {

std::string load_error(const std::string& yaml) {
  try {
    auto root = ConfigNode::load_string(yaml, "corridor.yaml");
    CorridorOptions::load(root);
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(CorridorOptions, DefaultsAreValidAndMatchTheShippedFile) {
  EXPECT_EQ(PolytopeOptions{}.validate(), "");
  EXPECT_EQ(CorridorOptions{}.validate(), "");
  auto root = ConfigNode::load_file(std::string(GUST_SOURCE_DIR) + "/config/corridor.yaml");
  const CorridorOptions o = CorridorOptions::load(root);
  EXPECT_TRUE(root.get<bool>("require_map", false));  // CorridorComponentConfig's keys
  EXPECT_DOUBLE_EQ(root.child("map_policy").get<double>("hidden_depth", -1.0), 0.5);
  root.finish();
  const CorridorOptions d;
  EXPECT_EQ(o.polytope.box_half_extent, d.polytope.box_half_extent);
  EXPECT_EQ(o.polytope.box_half_extent, Eigen::Vector3d(2, 2, 1));
  EXPECT_DOUBLE_EQ(o.polytope.inflation_radius, 0.12);
  EXPECT_EQ(o.polytope.max_halfspaces, 30);
  EXPECT_EQ(o.polytope.max_iterations, d.polytope.max_iterations);
  EXPECT_DOUBLE_EQ(o.polytope.convergence_tolerance, d.polytope.convergence_tolerance);
  EXPECT_DOUBLE_EQ(o.polytope.seed_margin, d.polytope.seed_margin);
  EXPECT_DOUBLE_EQ(o.polytope.mvie_tolerance, d.polytope.mvie_tolerance);
  EXPECT_EQ(o.polytope.initial_ellipsoid, d.polytope.initial_ellipsoid);
  EXPECT_EQ(o.polytope.initial_ellipsoid, InitialEllipsoid::kThin);
  EXPECT_EQ(o.polytope.final_mvie, d.polytope.final_mvie);
  EXPECT_EQ(o.polytope.metric, SeparationMetric::kInertia);
  EXPECT_EQ(o.polytope.inertia_powers, d.polytope.inertia_powers);
  EXPECT_EQ(o.polytope.inertia_powers, (std::vector<double>{0.75, 0.5, 1.0}));
  EXPECT_DOUBLE_EQ(o.seed_length, d.seed_length);
  EXPECT_DOUBLE_EQ(o.reuse_margin, d.reuse_margin);
  EXPECT_DOUBLE_EQ(o.chord_tolerance, d.chord_tolerance);
  EXPECT_EQ(o.max_polytopes, d.max_polytopes);
  EXPECT_DOUBLE_EQ(o.grid_cell, d.grid_cell);
}

TEST(CorridorOptions, ReadsKeys) {
  auto root = ConfigNode::load_string(
      "seed_length: 2.5\nmax_polytopes: 7\npolytope: {inflation_radius: 0.2, box_half_extent: [3, 2.5, 1.5], "
      "initial_ellipsoid: clearance, final_mvie: true, max_halfspaces: 12, metric: mvie, inertia_powers: [0.5, 1]}",
      "corridor.yaml");
  const CorridorOptions o = CorridorOptions::load(root);
  root.finish();
  EXPECT_DOUBLE_EQ(o.seed_length, 2.5);
  EXPECT_EQ(o.max_polytopes, 7);
  EXPECT_DOUBLE_EQ(o.polytope.inflation_radius, 0.2);
  EXPECT_EQ(o.polytope.box_half_extent, Eigen::Vector3d(3, 2.5, 1.5));
  EXPECT_EQ(o.polytope.initial_ellipsoid, InitialEllipsoid::kClearance);
  EXPECT_TRUE(o.polytope.final_mvie);
  EXPECT_EQ(o.polytope.max_halfspaces, 12);
  EXPECT_EQ(o.polytope.metric, SeparationMetric::kMvie);
  EXPECT_EQ(o.polytope.inertia_powers, (std::vector<double>{0.5, 1.0}));
}

TEST(CorridorOptions, ErrorsNameFileKeyValueAndRule) {
  std::string e = load_error("polytope: {inflation_radius: -0.1}");
  EXPECT_NE(e.find("corridor.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("polytope.inflation_radius"), std::string::npos) << e;
  EXPECT_NE(e.find("-0.1"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 5]"), std::string::npos) << e;

  e = load_error("polytope: {inflation_radius: 0.5, box_half_extent: [2, 0.5, 1]}");
  EXPECT_NE(e.find("polytope.box_half_extent"), std::string::npos) << e;
  EXPECT_NE(e.find("inflation_radius + 0.05"), std::string::npos) << e;

  e = load_error("polytope: {max_halfspaces: 5}");
  EXPECT_NE(e.find("polytope.max_halfspaces"), std::string::npos) << e;
  EXPECT_NE(e.find("[6, 200]"), std::string::npos) << e;

  e = load_error("polytope: {seed_margin: 0}");
  EXPECT_NE(e.find("polytope.seed_margin"), std::string::npos) << e;

  e = load_error("polytope: {initial_ellipsoid: round}");
  EXPECT_NE(e.find("polytope.initial_ellipsoid"), std::string::npos) << e;
  EXPECT_NE(e.find("thin"), std::string::npos) << e;

  e = load_error("polytope: {metric: john}");
  EXPECT_NE(e.find("polytope.metric"), std::string::npos) << e;
  EXPECT_NE(e.find("inertia"), std::string::npos) << e;

  e = load_error("polytope: {inertia_powers: [0.5, 2.5]}");
  EXPECT_NE(e.find("polytope.inertia_powers"), std::string::npos) << e;
  EXPECT_NE(e.find("2.5"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 2]"), std::string::npos) << e;

  e = load_error("polytope: {inertia_powers: []}");
  EXPECT_NE(e.find("polytope.inertia_powers"), std::string::npos) << e;
  EXPECT_NE(e.find("1 to 8"), std::string::npos) << e;

  e = load_error("seed_length: 0.01");
  EXPECT_NE(e.find("'seed_length'"), std::string::npos) << e;
  EXPECT_NE(e.find("[0.05, 10]"), std::string::npos) << e;

  e = load_error("max_polytopes: 0");
  EXPECT_NE(e.find("max_polytopes"), std::string::npos) << e;

  e = load_error("grid_cell: .nan");
  EXPECT_NE(e.find("grid_cell"), std::string::npos) << e;

  e = load_error("polytope: {max_iteration: 3}");  // typo: unknown key
  EXPECT_NE(e.find("max_iteration"), std::string::npos) << e;
}

TEST(CorridorOptions, ValidateNamesTheFirstBadField) {
  PolytopeOptions p;
  p.mvie_tolerance = 0.5;
  EXPECT_EQ(p.validate().rfind("mvie_tolerance = 0.5", 0), 0u) << p.validate();
  CorridorOptions c;
  c.polytope.max_iterations = 0;
  EXPECT_EQ(c.validate().rfind("polytope.max_iterations = 0", 0), 0u) << c.validate();
  c = CorridorOptions{};
  c.reuse_margin = -1;
  EXPECT_EQ(c.validate().rfind("reuse_margin = -1", 0), 0u) << c.validate();
}

TEST(CorridorOptions, BuildersRejectBadOptionsAtConstruction) {
  PolytopeOptions p;
  p.convergence_tolerance = 1.0;
  try {
    PolytopeBuilder b(p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("convergence_tolerance"), std::string::npos) << e.what();
  }
  CorridorOptions c;
  c.chord_tolerance = 2.0;
  EXPECT_THROW(CorridorBuilder b(c), std::invalid_argument);
}

TEST(CorridorOptions, FiriReferenceIsTheClassicRun) {
  const PolytopeOptions f = PolytopeOptions::firi_reference(4);
  EXPECT_EQ(f.validate(), "");
  EXPECT_EQ(f.max_iterations, 4);
  EXPECT_EQ(f.metric, SeparationMetric::kMvie);
  EXPECT_EQ(f.initial_ellipsoid, InitialEllipsoid::kThin);
  EXPECT_DOUBLE_EQ(f.convergence_tolerance, 0.0);
  EXPECT_TRUE(f.final_mvie);
}

}  // namespace
}  // namespace gust::corridor
