#include "gust/corridor/corridor_builder.hpp"

#include "gust/corridor/convex_polyhedron.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

namespace gust::corridor {

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kMaxSeedHalvings = 6;
constexpr double kDistanceTolerance = 1e-9;  // m

// The sampled path as a polyline parameterised by arc length.
class Polyline {
 public:
  explicit Polyline(const std::vector<Eigen::Vector3d>& p) : p_(p), cum_(p.size(), 0.0) {
    for (size_t i = 1; i < p.size(); ++i) cum_[i] = cum_[i - 1] + (p[i] - p[i - 1]).norm();
  }
  double length() const { return cum_.back(); }
  double at_sample(size_t i) const { return cum_[i]; }
  size_t size() const { return p_.size(); }
  // Index of the piece [i, i+1] holding u (the last piece for u = length).
  size_t piece(double u) const {
    const auto it = std::upper_bound(cum_.begin(), cum_.end(), u);
    const size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(0, it - cum_.begin() - 1));
    return std::min(i, p_.size() >= 2 ? p_.size() - 2 : 0);
  }
  Eigen::Vector3d point(double u) const {
    if (p_.size() == 1) return p_[0];
    const size_t i = piece(u);
    const double len = cum_[i + 1] - cum_[i];
    const double t = len > 0 ? std::clamp((u - cum_[i]) / len, 0.0, 1.0) : 0.0;
    return p_[i] + t * (p_[i + 1] - p_[i]);
  }
  size_t nearest_sample(double u) const {
    size_t best = 0;
    for (size_t i = 0; i < p_.size(); ++i)
      if (std::abs(cum_[i] - u) < std::abs(cum_[best] - u)) best = i;
    return best;
  }
  const Eigen::Vector3d& sample(size_t i) const { return p_[i]; }

 private:
  const std::vector<Eigen::Vector3d>& p_;
  std::vector<double> cum_;
};

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Seed end from u0: seed_length ahead, moved back to a sample while some sample between
// the ends leaves the chord by more than tol.
double seed_end(const Polyline& path, double u0, double seed_length, double tol) {
  double u1 = std::min(u0 + seed_length, path.length());
  for (;;) {
    const Eigen::Vector3d a = path.point(u0), b = path.point(u1);
    double last_inner = -1.0;
    bool ok = true;
    for (size_t i = 0; i < path.size(); ++i) {
      const double ui = path.at_sample(i);
      if (ui <= u0 || ui >= u1) continue;
      last_inner = std::max(last_inner, ui);
      ok = ok && segment_distance(path.sample(i), a, b) <= tol;
    }
    if (ok || last_inner <= u0) return u1;
    u1 = last_inner;
  }
}

// Farthest u >= u0 such that the path on [u0, u] has slack >= margin in P.
double advance_inside(const Polyline& path, const Polytope& P, double u0, double margin) {
  const double total = path.length();
  if (path.size() == 1 || u0 >= total) return total;
  double ua = u0;
  for (size_t i = path.piece(u0); i + 1 < path.size(); ++i) {
    const double ub = path.at_sample(i + 1);
    if (ub <= ua) continue;
    const Eigen::Vector3d xa = path.point(ua), xb = path.point(ub);
    const Eigen::VectorXd sa = P.offsets - P.normals * xa - Eigen::VectorXd::Constant(P.size(), margin);
    const Eigen::VectorXd sb = P.offsets - P.normals * xb - Eigen::VectorXd::Constant(P.size(), margin);
    double t_exit = 1.0;
    for (int k = 0; k < P.size(); ++k) {
      if (sb(k) >= 0) continue;
      t_exit = std::min(t_exit, sa(k) <= 0 ? 0.0 : sa(k) / (sa(k) - sb(k)));
    }
    if (t_exit < 1.0) return ua + t_exit * (ub - ua);
    ua = ub;
  }
  return total;
}

std::string at(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
  return buf;
}

}  // namespace

const char* to_string(CorridorTermination t) {
  switch (t) {
    case CorridorTermination::kSuccess:
      return "success";
    case CorridorTermination::kSeedInCollision:
      return "seed in collision";
    case CorridorTermination::kPolytopeLimit:
      return "polytope limit";
    case CorridorTermination::kPolytopeFailed:
      return "polytope failed";
    case CorridorTermination::kInvalidInput:
      return "invalid input";
  }
  return "?";
}

bool obstacle_region(const std::vector<Eigen::Vector3d>& samples, const PolytopeOptions& options,
                     Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  if (samples.empty()) return false;
  Eigen::Vector3d a = samples.front(), b = samples.front();
  for (const Eigen::Vector3d& p : samples) {
    if (!p.allFinite()) return false;
    a = a.cwiseMin(p);
    b = b.cwiseMax(p);
  }
  *lo = a - options.box_half_extent;
  *hi = b + options.box_half_extent;
  return true;
}

int first_blocked_polytope(const Corridor& corridor, const std::vector<Eigen::Vector3d>& points, double radius) {
  // Points that defined a halfspace sit at exactly `radius` up to rounding.
  radius -= kDistanceTolerance;
  for (size_t k = 0; k < corridor.polytopes.size(); ++k) {
    const Polytope& P = corridor.polytopes[k];
    if (P.size() == 0) continue;
    std::optional<ConvexPolyhedron> poly;  // built only when a point needs the exact test
    for (const Eigen::Vector3d& p : points) {
      if (!p.allFinite()) continue;
      if ((P.normals * p - P.offsets).maxCoeff() >= radius) continue;
      if (!poly) poly = ConvexPolyhedron::from_halfspaces(P.normals, P.offsets);
      if (poly->distance(p) < radius) return static_cast<int>(k);
    }
  }
  return -1;
}

namespace {
const CorridorOptions& checked(const CorridorOptions& o) {
  const std::string err = o.validate();
  if (!err.empty()) throw std::invalid_argument("CorridorOptions: " + err);
  return o;
}
}  // namespace

CorridorBuilder::CorridorBuilder(const CorridorOptions& options)
    : options_(checked(options)), polytope_builder_(options.polytope) {}

bool CorridorBuilder::build(const std::vector<Eigen::Vector3d>& samples, const std::vector<Eigen::Vector3d>& cloud,
                            Corridor* out, CorridorSummary* summary) {
  const PointGrid grid(cloud, options_.grid_cell);
  return build(samples, grid, out, summary);
}

bool CorridorBuilder::build(const std::vector<Eigen::Vector3d>& samples, const PointGrid& grid, Corridor* out,
                            CorridorSummary* summary) {
  const auto t0 = Clock::now();
  CorridorSummary& sum = *summary;
  sum = CorridorSummary{};
  *out = Corridor{};
  sum.samples = samples.size();
  const auto finish = [&](CorridorTermination t, std::string message) {
    sum.termination = t;
    sum.message = std::move(message);
    sum.usable = t == CorridorTermination::kSuccess;
    sum.polytopes = static_cast<int>(out->polytopes.size());
    sum.total_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (!sum.usable) *out = Corridor{};
    return sum.usable;
  };
  if (samples.empty()) return finish(CorridorTermination::kInvalidInput, "no path samples");
  for (size_t i = 0; i < samples.size(); ++i)
    if (!samples[i].allFinite()) {
      sum.failed_sample = static_cast<int>(i);
      return finish(CorridorTermination::kInvalidInput, "path sample " + std::to_string(i) + " is not finite");
    }
  const Polyline path(samples);
  sum.path_length_m = path.length();
  out->sample_polytope.assign(samples.size(), 0);

  double u0 = 0.0;
  size_t next_sample = 0;  // first sample not assigned yet
  for (;;) {
    if (static_cast<int>(out->polytopes.size()) >= options_.max_polytopes) {
      sum.failed_sample = static_cast<int>(path.nearest_sample(u0));
      return finish(CorridorTermination::kPolytopeLimit,
                    "max_polytopes = " + std::to_string(options_.max_polytopes) + " reached at " +
                        at(path.point(u0)) + " (arc length " + std::to_string(u0) + " of " +
                        std::to_string(path.length()) + " m)");
    }
    double u1 = seed_end(path, u0, options_.seed_length, options_.chord_tolerance);
    Polytope poly;
    PolytopeSummary ps;
    bool ok = false;
    for (int halving = 0;; ++halving) {
      ok = polytope_builder_.build(grid, path.point(u0), path.point(u1), &poly, &ps);
      if (ok || ps.termination != PolytopeTermination::kSeedInCollision || halving == kMaxSeedHalvings ||
          u1 <= u0)
        break;
      ++sum.seed_retries;
      u1 = u0 + 0.5 * (u1 - u0);
    }
    sum.polytope_us_max = std::max(sum.polytope_us_max, ps.total_us);
    sum.polytope_summaries.push_back(ps);
    if (!ok) {
      sum.failed_sample = static_cast<int>(path.nearest_sample(u0));
      const bool collision = ps.termination == PolytopeTermination::kSeedInCollision;
      return finish(collision ? CorridorTermination::kSeedInCollision : CorridorTermination::kPolytopeFailed,
                    "polytope " + std::to_string(out->polytopes.size()) + " at " + at(path.point(u0)) +
                        " (near sample " + std::to_string(sum.failed_sample) + "): " + ps.message);
    }
    sum.cap_exceeded += ps.cap_exceeded ? 1 : 0;
    // Half the start's own slack at most, so the walk always advances (slack is 1-Lipschitz).
    const double reuse = std::min(options_.reuse_margin, 0.5 * poly.slack(path.point(u0)));
    double u2 = advance_inside(path, poly, u0, reuse);
    const bool last = u2 >= path.length();
    const uint32_t k = static_cast<uint32_t>(out->polytopes.size());
    while (next_sample < samples.size() && (last || path.at_sample(next_sample) <= u2))
      out->sample_polytope[next_sample++] = k;
    out->polytopes.push_back(std::move(poly));
    if (last) break;
    u0 = u2;
  }
  return finish(CorridorTermination::kSuccess, "success");
}

}  // namespace gust::corridor
