#include "gust/corridor/polytope_options.hpp"

#include <cmath>
#include <sstream>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::corridor {

namespace {
using validate::num;
using validate::in;
std::string bad(const std::string& key, double value, const std::string& rule) {
  return key + " = " + num(value) + ": must be " + rule;
}
}  // namespace

std::string PolytopeOptions::validate() const {
  if (!in(inflation_radius, 0.0, 5.0)) return bad("inflation_radius", inflation_radius, "in [0, 5] m");
  for (int k = 0; k < 3; ++k)
    if (!in(box_half_extent[k], inflation_radius + 0.05, 50.0))
      return bad("box_half_extent", box_half_extent[k],
                 "in [inflation_radius + 0.05, 50] m on every axis (inflation_radius = " +
                     num(inflation_radius) + ")");
  if (max_halfspaces < 6 || max_halfspaces > 200)
    return bad("max_halfspaces", max_halfspaces, "in [6, 200] (the 6 box faces count)");
  if (inertia_powers.empty() || inertia_powers.size() > 8)
    return bad("inertia_powers", static_cast<double>(inertia_powers.size()), "1 to 8 values (count given)");
  for (double p : inertia_powers)
    if (!in(p, 0.0, 2.0)) return bad("inertia_powers", p, "in [0, 2] each");
  if (max_iterations < 1 || max_iterations > 50)
    return bad("max_iterations", max_iterations, "in [1, 50]");
  if (!(std::isfinite(convergence_tolerance) && convergence_tolerance >= 0 &&
        convergence_tolerance < 1))
    return bad("convergence_tolerance", convergence_tolerance, "in [0, 1)");
  if (!in(seed_margin, 1e-3, 1.0)) return bad("seed_margin", seed_margin, "in [0.001, 1] m");
  if (!in(mvie_tolerance, 1e-6, 0.1)) return bad("mvie_tolerance", mvie_tolerance, "in [1e-6, 0.1]");
  return {};
}

PolytopeOptions PolytopeOptions::load(const ConfigNode& node) {
  PolytopeOptions o;
  o.box_half_extent = node.get<Eigen::Vector3d>("box_half_extent", o.box_half_extent);
  o.inflation_radius = node.get<double>("inflation_radius", o.inflation_radius);
  o.max_halfspaces = node.get<int>("max_halfspaces", o.max_halfspaces);
  const std::string metric = node.get<std::string>("metric", "inertia", one_of({"inertia", "mvie"}));
  o.metric = metric == "mvie" ? SeparationMetric::kMvie : SeparationMetric::kInertia;
  o.inertia_powers = node.get<std::vector<double>>("inertia_powers", o.inertia_powers);
  o.max_iterations = node.get<int>("max_iterations", o.max_iterations);
  o.convergence_tolerance = node.get<double>("convergence_tolerance", o.convergence_tolerance);
  o.seed_margin = node.get<double>("seed_margin", o.seed_margin);
  o.mvie_tolerance = node.get<double>("mvie_tolerance", o.mvie_tolerance);
  const std::string init = node.get<std::string>(
      "initial_ellipsoid", "clearance", one_of({"clearance", "thin"}));
  o.initial_ellipsoid = init == "thin" ? InitialEllipsoid::kThin : InitialEllipsoid::kClearance;
  o.final_mvie = node.get<bool>("final_mvie", o.final_mvie);
  const std::string err = o.validate();
  if (!err.empty()) node.fail(err.substr(0, err.find(' ')), err);
  return o;
}

PolytopeOptions PolytopeOptions::firi_reference(int iterations) {
  PolytopeOptions o;
  o.metric = SeparationMetric::kMvie;
  o.max_iterations = iterations;
  o.convergence_tolerance = 0.0;
  o.mvie_tolerance = 1e-4;
  o.initial_ellipsoid = InitialEllipsoid::kThin;
  o.final_mvie = true;
  return o;
}

std::string CorridorOptions::validate() const {
  const std::string p = polytope.validate();
  if (!p.empty()) return "polytope." + p;
  if (!in(seed_length, 0.05, 10.0)) return bad("seed_length", seed_length, "in [0.05, 10] m");
  if (!in(reuse_margin, 0.01, 2.0)) return bad("reuse_margin", reuse_margin, "in [0.01, 2] m");
  if (!in(chord_tolerance, 0.0, 1.0))
    return bad("chord_tolerance", chord_tolerance, "in [0, 1] m");
  if (max_polytopes < 1 || max_polytopes > 10000)
    return bad("max_polytopes", max_polytopes, "in [1, 10000]");
  if (!in(grid_cell, 0.05, 10.0)) return bad("grid_cell", grid_cell, "in [0.05, 10] m");
  return {};
}

CorridorOptions CorridorOptions::load(const ConfigNode& node) {
  CorridorOptions o;
  o.polytope = PolytopeOptions::load(node.child("polytope"));
  o.seed_length = node.get<double>("seed_length", o.seed_length);
  o.reuse_margin = node.get<double>("reuse_margin", o.reuse_margin);
  o.chord_tolerance = node.get<double>("chord_tolerance", o.chord_tolerance);
  o.max_polytopes = node.get<int>("max_polytopes", o.max_polytopes);
  o.grid_cell = node.get<double>("grid_cell", o.grid_cell);
  const std::string err = o.validate();
  if (!err.empty()) node.fail(err.substr(0, err.find(' ')), err);
  return o;
}

}  // namespace gust::corridor
