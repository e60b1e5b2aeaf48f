#include "gust/corridor/polytope_builder.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "gust/corridor/convex_polyhedron.hpp"

namespace gust::corridor {

namespace {

using Clock = std::chrono::steady_clock;
double us_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// A seed closer than this (beyond the inflation radius) to a point counts as in collision:
// the halfspaces need room for a positive seed margin.
constexpr double kMinFreeClearance = 1e-3;  // m
// Each rebuild for the halfspace cap shrinks the box by this factor.
constexpr double kBoxShrink = 0.75;
constexpr int kMaxBoxShrinks = 3;

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
  const Eigen::Vector3d d = e - s;
  const double l2 = d.squaredNorm();
  if (!(l2 > 0)) return s;
  return s + std::clamp((p - s).dot(d) / l2, 0.0, 1.0) * d;
}

// Minimum-norm point of p + cone{p - q0, p - q1}: the dual of "the plane through p, with
// q0 and q1 on the origin's side, farthest from the origin" (max n.p, |n| <= 1,
// n.(p - q_j) >= 0). The optimum lies in the relative interior of one face of the cone, so
// it is the shortest of the per-face unconstrained minimisers that are feasible.
Eigen::Vector3d min_norm_in_cone(const Eigen::Vector3d& p, const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const Eigen::Vector3d u0 = p - q0, u1 = p - q1;
  Eigen::Vector3d best = p;
  double best2 = p.squaredNorm();
  const auto consider = [&](const Eigen::Vector3d& x) {
    const double n2 = x.squaredNorm();
    if (n2 < best2) {
      best = x;
      best2 = n2;
    }
  };
  const double g00 = u0.squaredNorm(), g11 = u1.squaredNorm(), g01 = u0.dot(u1);
  const double r0 = -p.dot(u0), r1 = -p.dot(u1);
  if (g00 > 0 && r0 > 0) consider(p + (r0 / g00) * u0);
  if (g11 > 0 && r1 > 0) consider(p + (r1 / g11) * u1);
  const double det = g00 * g11 - g01 * g01;
  if (det > 1e-12 * g00 * g11) {
    const double l0 = (r0 * g11 - r1 * g01) / det;
    const double l1 = (r1 * g00 - r0 * g01) / det;
    if (l0 > 0 && l1 > 0) consider(p + l0 * u0 + l1 * u1);
  }
  return best;
}

// Shrinks e about its centre until it lies inside {A x <= b} with its support at most
// `fill` x the centre slack. False when the centre is not strictly inside.
bool fit_inside(const HalfspaceNormals& A, const Eigen::VectorXd& b, double fill, Ellipsoid* e) {
  double scale = 1.0;
  for (int i = 0; i < A.rows(); ++i) {
    const Eigen::Vector3d a = A.row(i).transpose();
    const double c = b(i) - a.dot(e->center);
    if (!(c > 0)) return false;
    const double w = (e->shape.transpose() * a).norm();
    if (w > 0) scale = std::min(scale, fill * c / w);
  }
  e->shape *= scale;
  return scale > 0;
}

// Lower-triangular shape of the ellipsoid with semi-axis `along` on `dir` and `across`
// on the two other axes.
Ellipsoid seed_ellipsoid(const Eigen::Vector3d& s, const Eigen::Vector3d& e, double along, double across) {
  Eigen::Vector3d dir = e - s;
  dir = dir.norm() > 1e-12 ? Eigen::Vector3d(dir.normalized()) : Eigen::Vector3d::UnitX();
  const Eigen::Matrix3d m = across * across * Eigen::Matrix3d::Identity() +
                            (along * along - across * across) * dir * dir.transpose();
  Ellipsoid out;
  out.center = 0.5 * (s + e);
  out.shape = m.llt().matrixL();
  return out;
}

// Inertia ellipsoid of a polyhedron: its centroid and sqrt(5 x covariance) of the uniform
// distribution over it (an ellipsoid is its own inertia ellipsoid). False if degenerate.
bool inertia_ellipsoid(const ConvexPolyhedron& poly, Ellipsoid* out) {
  if (poly.empty()) return false;
  const Eigen::Vector3d o = poly.faces().front().loop.front();
  double vol = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  // Tetrahedra (o, fan triangle of every face); o is a vertex, so the signs agree.
  for (const ConvexPolyhedron::Face& f : poly.faces())
    for (size_t i = 1; i + 1 < f.loop.size(); ++i) {
      const Eigen::Vector3d a = f.loop[0] - o, b = f.loop[i] - o, d = f.loop[i + 1] - o;
      const double v = a.dot(b.cross(d)) / 6.0;
      const Eigen::Vector3d sum3 = a + b + d;
      vol += v;
      first += (v / 4.0) * sum3;
      second += (v / 20.0) * (a * a.transpose() + b * b.transpose() + d * d.transpose() + sum3 * sum3.transpose());
    }
  if (!(std::abs(vol) > 1e-12)) return false;
  const Eigen::Vector3d mu = first / vol;
  const Eigen::LLT<Eigen::Matrix3d> llt(5.0 * (second / vol - mu * mu.transpose()));
  if (llt.info() != Eigen::Success) return false;
  out->center = o + mu;
  out->shape = llt.matrixL();
  return out->shape.allFinite() && out->center.allFinite();
}

// e with its semi-axes raised to `power` (1: unchanged; < 1 rounder; 0: a unit ball). The
// separation depends on the metric's shape, not its scale.
Ellipsoid powered(const Ellipsoid& e, double power) {
  if (power == 1.0) return e;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(e.shape * e.shape.transpose());
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(1e-18).array().pow(power);
  Ellipsoid out;
  out.center = e.center;
  out.shape = (es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose()).llt().matrixL();
  return out.shape.allFinite() ? out : e;
}

std::string fmt(const char* f, double a, double b, double c, double d, double g) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), f, a, b, c, d, g);
  return buf;
}

}  // namespace

const char* to_string(PolytopeTermination t) {
  switch (t) {
    case PolytopeTermination::kConverged:
      return "converged";
    case PolytopeTermination::kIterationLimit:
      return "iteration limit";
    case PolytopeTermination::kSeedInCollision:
      return "seed in collision";
    case PolytopeTermination::kInvalidInput:
      return "invalid input";
  }
  return "?";
}

PolytopeBuilder::PolytopeBuilder(const PolytopeOptions& options) : options_(options) {
  const std::string err = options_.validate();
  if (!err.empty()) throw std::invalid_argument("PolytopeOptions: " + err);
  mvie_options_.tolerance = options_.mvie_tolerance;
}

bool PolytopeBuilder::build(const PointGrid& grid, const Eigen::Vector3d& seed_start,
                            const Eigen::Vector3d& seed_end, Polytope* out, PolytopeSummary* summary) {
  return build_impl(
      [&grid](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<Eigen::Vector3d>* pts) {
        grid.crop(lo, hi, pts);
      },
      seed_start, seed_end, out, summary);
}

bool PolytopeBuilder::build(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& seed_start,
                            const Eigen::Vector3d& seed_end, Polytope* out, PolytopeSummary* summary) {
  return build_impl(
      [&points](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<Eigen::Vector3d>* pts) {
        for (const Eigen::Vector3d& p : points)
          if (p.allFinite() && (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())
            pts->push_back(p);
      },
      seed_start, seed_end, out, summary);
}

template <class Crop>
bool PolytopeBuilder::build_impl(const Crop& crop, const Eigen::Vector3d& s, const Eigen::Vector3d& e,
                                 Polytope* out, PolytopeSummary* summary) {
  const auto t0 = Clock::now();
  PolytopeSummary& sum = *summary;
  sum = PolytopeSummary{};
  sum.iterations_requested = options_.max_iterations;
  *out = Polytope{};
  if (!s.allFinite() || !e.allFinite()) {
    sum.termination = PolytopeTermination::kInvalidInput;
    sum.message = "seed segment is not finite";
    sum.total_us = us_since(t0);
    return false;
  }
  const double r = options_.inflation_radius;
  Eigen::Vector3d half = options_.box_half_extent;
  Polytope candidate;
  for (int shrink = 0;; ++shrink) {
    const auto tc = Clock::now();
    const Eigen::Vector3d lo = s.cwiseMin(e) - half, hi = s.cwiseMax(e) + half;
    box_points_.clear();
    crop(lo, hi, &box_points_);
    sum.crop_us += us_since(tc);
    sum.box_shrinks = shrink;
    const bool ok = attempt(s, e, lo, hi, &candidate, &sum);
    if (!ok) break;
    const bool fits = candidate.size() <= options_.max_halfspaces;
    const Eigen::Vector3d smaller = (half * kBoxShrink).cwiseMax(Eigen::Vector3d::Constant(r + 0.05));
    if (fits || shrink == kMaxBoxShrinks || smaller == half) {
      sum.cap_exceeded = !fits;
      *out = std::move(candidate);
      break;
    }
    half = smaller;
  }
  sum.total_us = us_since(t0);
  return sum.usable;
}

bool PolytopeBuilder::attempt(const Eigen::Vector3d& s, const Eigen::Vector3d& e, const Eigen::Vector3d& lo,
                              const Eigen::Vector3d& hi, Polytope* out, PolytopeSummary* summary) {
  PolytopeSummary& sum = *summary;
  const double r = options_.inflation_radius;
  sum.points_in_box = box_points_.size();
  sum.usable = false;

  // Seed clearance.
  double clear2 = std::numeric_limits<double>::infinity();
  Eigen::Vector3d nearest = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : box_points_) {
    const double d2 = (closest_on_segment(p, s, e) - p).squaredNorm();
    if (d2 < clear2) {
      clear2 = d2;
      nearest = p;
    }
  }
  const double clearance = std::sqrt(clear2);
  sum.seed_clearance = clearance;
  if (clearance < r + kMinFreeClearance) {
    sum.termination = PolytopeTermination::kSeedInCollision;
    sum.message = fmt("obstacle point (%.3f, %.3f, %.3f) is %.4f m from the seed segment; the inflation radius "
                      "is %.3f m (free clearance must be > 1 mm)",
                      nearest.x(), nearest.y(), nearest.z(), clearance, r);
    return false;
  }
  const Eigen::Vector3d box_hi = hi - Eigen::Vector3d::Constant(r), box_lo = lo + Eigen::Vector3d::Constant(r);
  const double box_room = std::min((box_hi - s.cwiseMax(e)).minCoeff(), (s.cwiseMin(e) - box_lo).minCoeff());
  const double free = std::min(clearance - r, box_room);
  const double margin = std::min(options_.seed_margin, 0.5 * free);
  sum.seed_margin = margin;

  box_normals_.resize(6, 3);
  box_offsets_.resize(6);
  for (int k = 0; k < 3; ++k) {
    box_normals_.row(2 * k) = Eigen::Vector3d::Unit(k).transpose();
    box_offsets_(2 * k) = box_hi(k);
    box_normals_.row(2 * k + 1) = -Eigen::Vector3d::Unit(k).transpose();
    box_offsets_(2 * k + 1) = -box_lo(k);
  }

  const double seed_len = (e - s).norm();
  Ellipsoid ell;
  if (options_.initial_ellipsoid == InitialEllipsoid::kClearance) {
    const double rho = 0.9 * free;
    ell = seed_ellipsoid(s, e, 0.5 * seed_len + rho, rho);
  } else {
    const double rho = std::min(0.05, 0.5 * free);
    ell = seed_ellipsoid(s, e, 0.5 * seed_len + rho, rho);
  }
  const Eigen::Vector3d c = 0.5 * (s + e);
  const double bound = (hi - lo).maxCoeff() + 1.0;
  sum.termination = PolytopeTermination::kIterationLimit;
  const bool ok = options_.metric == SeparationMetric::kInertia
                      ? inertia_rounds(s, e, margin, c, bound, ell, out, summary)
                      : mvie_rounds(s, e, margin, c, bound, ell, out, summary);
  out->seed_start = s;
  out->seed_end = e;
  if (ok && options_.final_mvie && !sum.final_is_mvie) {
    const auto tm = Clock::now();
    Ellipsoid start = out->ellipsoid, next;
    if (fit_inside(out->normals, out->offsets, 0.9, &start)) {
      const MvieSummary ms = solve_mvie(out->normals, out->offsets, start, mvie_options_, &next);
      ++sum.mvie_solves;
      sum.mvie_newton_steps += ms.newton_steps;
      if (ms.usable) {
        out->ellipsoid = next;
        sum.final_is_mvie = true;
      }
    }
    sum.mvie_us += us_since(tm);
  }
  // Not the MVIE of the result: shrink it about its centre until it is inscribed.
  if (ok && !sum.final_is_mvie && !fit_inside(out->normals, out->offsets, 1.0 - 1e-9, &out->ellipsoid)) {
    out->ellipsoid.center = c;
    out->ellipsoid.shape = 0.5 * std::max(0.0, out->slack(c)) * Eigen::Matrix3d::Identity();
  }
  const int kept = out->size();
  sum.halfspaces = kept;
  sum.volume_m3 = out->volume_m3;
  sum.ellipsoid_volume_m3 = out->ellipsoid.volume();
  sum.usable = ok && kept >= 4 && out->volume_m3 > 0;
  sum.message = sum.usable ? std::string(to_string(sum.termination)) : "polytope collapsed (numerical failure)";
  return sum.usable;
}

int PolytopeBuilder::separation_round(const Ellipsoid& metric, const Eigen::Vector3d& s, const Eigen::Vector3d& e,
                                      double margin, bool box_first, PolytopeSummary* summary) {
  const auto ts = Clock::now();
  const int blended = separate(metric, s, e, margin);
  const int m = static_cast<int>(normals_.size());
  A_.resize(m + 6, 3);
  b_.resize(m + 6);
  // Box faces first for the reduction (the clipping then starts from the box, not a large
  // cube), last for the MVIE path (the reference run keeps its historic row order).
  const int first = box_first ? 6 : 0;
  for (int i = 0; i < m; ++i) {
    A_.row(first + i) = normals_[static_cast<size_t>(i)].transpose();
    b_(first + i) = offsets_[static_cast<size_t>(i)];
  }
  A_.middleRows(box_first ? 0 : m, 6) = box_normals_;
  b_.segment(box_first ? 0 : m, 6) = box_offsets_;
  summary->separation_us += us_since(ts);
  return blended;
}

void PolytopeBuilder::store_facets(const ConvexPolyhedron& poly, Polytope* out) const {
  int kept = 0;
  for (int i = 0; i < A_.rows(); ++i) kept += poly.facet()[static_cast<size_t>(i)] ? 1 : 0;
  out->normals.resize(kept, 3);
  out->offsets.resize(kept);
  for (int i = 0, k = 0; i < A_.rows(); ++i)
    if (poly.facet()[static_cast<size_t>(i)]) {
      out->normals.row(k) = A_.row(i);
      out->offsets(k) = b_(i);
      ++k;
    }
}

// Classic FIRI: separate in the metric of the last MVIE; only the last polytope is reduced.
bool PolytopeBuilder::mvie_rounds(const Eigen::Vector3d& s, const Eigen::Vector3d& e, double margin,
                                  const Eigen::Vector3d& c, double bound, Ellipsoid ell, Polytope* out,
                                  PolytopeSummary* summary) {
  PolytopeSummary& sum = *summary;
  double prev_volume = ell.volume();
  int round = 0;
  for (round = 1; round <= options_.max_iterations; ++round) {
    sum.halfspaces_blended = separation_round(ell, s, e, margin, false, summary);
    sum.final_is_mvie = false;
    if (round == options_.max_iterations && !options_.final_mvie) break;
    const auto tm = Clock::now();
    Ellipsoid start = ell;
    if (!fit_inside(A_, b_, 0.9, &start)) {
      // The old centre is cut off: restart from a ball at the seed midpoint.
      start.center = c;
      start.shape = 0.5 * std::max(1e-6, (b_ - A_ * start.center).minCoeff()) * Eigen::Matrix3d::Identity();
    }
    Ellipsoid next;
    const MvieSummary ms = solve_mvie(A_, b_, start, mvie_options_, &next);
    ++sum.mvie_solves;
    sum.mvie_newton_steps += ms.newton_steps;
    sum.mvie_us += us_since(tm);
    if (!ms.usable) next = start;
    ell = next;
    sum.final_is_mvie = ms.usable;
    const double vol = ell.volume();
    const bool small_growth = vol < prev_volume * (1.0 + options_.convergence_tolerance);
    prev_volume = vol;
    if (small_growth && round < options_.max_iterations) {
      sum.termination = PolytopeTermination::kConverged;
      break;
    }
  }
  sum.iterations_used = std::min(round, options_.max_iterations);
  sum.best_round = sum.iterations_used;
  sum.halfspaces_separating = static_cast<int>(b_.size());
  // Exact redundancy removal, in coordinates centred on the seed for conditioning.
  const auto tr = Clock::now();
  const ConvexPolyhedron poly = ConvexPolyhedron::from_halfspaces(A_, b_ - A_ * c, bound);
  store_facets(poly, out);
  out->volume_m3 = poly.volume();
  out->ellipsoid = ell;
  sum.reduce_us += us_since(tr);
  return true;
}

// Separate in the inertia metric of the largest polytope so far (axes raised to the current
// power); a round that grows the volume by less than convergence_tolerance moves on to the
// next power; stop when every power in turn has failed to grow it. Every round's polytope is
// reduced exactly and the largest one is the result.
bool PolytopeBuilder::inertia_rounds(const Eigen::Vector3d& s, const Eigen::Vector3d& e, double margin,
                                     const Eigen::Vector3d& c, double bound, Ellipsoid ell, Polytope* out,
                                     PolytopeSummary* summary) {
  PolytopeSummary& sum = *summary;
  const std::vector<double>& powers = options_.inertia_powers;
  const int n_powers = static_cast<int>(powers.size());
  double best = -1.0;
  Ellipsoid best_inertia = ell;
  int power = 0, stalled = 0, round = 0;
  sum.metric_switches = 0;
  for (round = 1; round <= options_.max_iterations; ++round) {
    const int blended = separation_round(ell, s, e, margin, true, summary);
    const auto tr = Clock::now();
    const ConvexPolyhedron poly = ConvexPolyhedron::from_halfspaces(A_, b_ - A_ * c, bound);
    const double volume = poly.volume();
    const bool grew = volume > best * (1.0 + options_.convergence_tolerance);
    if (volume > best) {
      best = volume;
      store_facets(poly, out);
      out->volume_m3 = volume;
      out->ellipsoid = ell;
      sum.best_round = round;
      sum.halfspaces_blended = blended;
      sum.halfspaces_separating = static_cast<int>(b_.size());
      if (inertia_ellipsoid(poly, &best_inertia)) best_inertia.center += c;
    }
    sum.reduce_us += us_since(tr);
    if (!grew) {
      if (++stalled >= n_powers) {
        sum.termination = PolytopeTermination::kConverged;
        break;
      }
      power = (power + 1) % n_powers;
      ++sum.metric_switches;
    } else {
      stalled = 0;
    }
    ell = powered(best_inertia, powers[static_cast<size_t>(power)]);
  }
  sum.iterations_used = std::min(round, options_.max_iterations);
  sum.final_is_mvie = false;
  return best > 0;
}

int PolytopeBuilder::separate(const Ellipsoid& metric, const Eigen::Vector3d& s, const Eigen::Vector3d& e,
                              double margin) {
  int blended = 0;
  const double r = options_.inflation_radius;
  normals_.clear();
  offsets_.clear();
  const auto L = metric.shape.triangularView<Eigen::Lower>();
  const Eigen::Matrix3d Linv = L.solve(Eigen::Matrix3d::Identity());
  const Eigen::Vector3d d = metric.center;
  // Remaining points as columns (x, y, z, metric distance): the drop pass below is then a
  // branch-free compaction.
  const size_t n = box_points_.size();
  rx_.resize(n);
  ry_.resize(n);
  rz_.resize(n);
  metric_dist_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& q = box_points_[i];
    rx_[i] = q.x();
    ry_[i] = q.y();
    rz_[i] = q.z();
    metric_dist_[i] = (Linv * (q - d)).squaredNorm();
  }
  const Eigen::Vector3d qs = Linv * (s - d), qe = Linv * (e - d);

  // Index of the remaining point nearest in the metric (the first of equals); the drop pass
  // below finds the next one while it compacts.
  size_t j = static_cast<size_t>(std::min_element(metric_dist_.begin(), metric_dist_.end()) - metric_dist_.begin());
  size_t remaining = n;
  while (remaining > 0) {
    const Eigen::Vector3d p(rx_[j], ry_[j], rz_[j]);
    // Normal farthest from the ellipsoid centre in its metric, seed on the inner side.
    const Eigen::Vector3d x = min_norm_in_cone(Linv * (p - d), qs, qe);
    Eigen::Vector3d a_opt = Eigen::Vector3d::Zero();
    if (x.norm() > 1e-12) a_opt = (Linv.transpose() * x).normalized();
    // Inflation: the plane moves r towards the seed; the seed must stay margin inside:
    // g(a) = min_j a.(p - q_j) - (r + margin)|a| >= 0 (concave in a).
    const auto g = [&](const Eigen::Vector3d& a) {
      return std::min(a.dot(p - s), a.dot(p - e)) - (r + margin) * a.norm();
    };
    Eigen::Vector3d a = a_opt;
    if (!(a_opt.norm() > 0.5) || g(a_opt) < 0) {
      // Seed-to-point direction keeps it with slack clearance - r - margin >= margin.
      const Eigen::Vector3d a0 = (p - closest_on_segment(p, s, e)).normalized();
      double lo = 0.0, hi = 1.0;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (g((1 - mid) * a_opt + mid * a0) >= 0 ? hi : lo) = mid;
      }
      a = ((1 - hi) * a_opt + hi * a0).normalized();
      if (g(a) < 0) a = a0;
      ++blended;
    }
    const double off = a.x() * p.x() + a.y() * p.y() + a.z() * p.z() - r;
    normals_.push_back(a);
    offsets_.push_back(off);
    // Drop every point whose r-ball the halfspace excludes (p itself included).
    const double ax = a.x(), ay = a.y(), az = a.z();
    size_t w = 0, next = 0;
    double next_dist = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < remaining; ++i) {
      const double xi = rx_[i], yi = ry_[i], zi = rz_[i], di = metric_dist_[i];
      const bool keep = (i != j) & (ax * xi + ay * yi + az * zi - r < off);
      if (keep & (di < next_dist)) {
        next_dist = di;
        next = w;
      }
      rx_[w] = xi;
      ry_[w] = yi;
      rz_[w] = zi;
      metric_dist_[w] = di;
      w += keep ? 1 : 0;
    }
    remaining = w;
    j = next;
  }
  return blended;
}

}  // namespace gust::corridor
