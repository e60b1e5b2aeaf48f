#include "gust/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gust::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Rotation of a point/direction into a box frame (inverse yaw about z).
Eigen::Vector3d to_box_frame(double c, double s, const Eigen::Vector3d& v) {
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z()};
}
Eigen::Vector3d from_box_frame(double c, double s, const Eigen::Vector3d& v) {
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

// Entry/exit interval of a ray along one slab |o + t d| <= half; false when missed.
bool slab(double o, double d, double lo, double hi, double* t0, double* t1) {
  if (std::abs(d) < 1e-12) {
    if (o < lo || o > hi) return false;
    return true;
  }
  double a = (lo - o) / d;
  double b = (hi - o) / d;
  if (a > b) std::swap(a, b);
  *t0 = std::max(*t0, a);
  *t1 = std::min(*t1, b);
  return *t0 <= *t1;
}

double aabb_distance(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.norm();
}

}  // namespace

Eigen::Vector3d DepthCameraModel::ray(int u, int v) const {
  const double fx = 0.5 * width / std::tan(0.5 * fov_h_deg * M_PI / 180.0);
  const double fy = 0.5 * height / std::tan(0.5 * fov_v_deg * M_PI / 180.0);
  return Eigen::Vector3d(1.0, (0.5 * width - (u + 0.5)) / fx, (0.5 * height - (v + 0.5)) / fy)
      .normalized();
}

World::World(const WorldSpec& spec)
    : ground_(spec.ground), bounds_min_(spec.bounds_min), bounds_max_(spec.bounds_max) {
  if (!((bounds_min_.array() < bounds_max_.array()).all()))
    throw std::invalid_argument("World: bounds_min must be < bounds_max on every axis");
  for (const auto& b : spec.boxes) {
    if (!((b.half_extents.array() > 0).all()))
      throw std::invalid_argument("World: box half extents must be > 0");
    Obstacle o{Kind::kBox, b, Cylinder{}, {}, {}};
    const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
    const Eigen::Vector3d ext(c * b.half_extents.x() + s * b.half_extents.y(),
                              s * b.half_extents.x() + c * b.half_extents.y(), b.half_extents.z());
    o.aabb_min = b.center - ext;
    o.aabb_max = b.center + ext;
    obstacles_.push_back(o);
  }
  for (const auto& cy : spec.cylinders) {
    if (!(cy.radius > 0) || !(cy.z_max > cy.z_min))
      throw std::invalid_argument("World: cylinder needs radius > 0 and z_max > z_min");
    Obstacle o{Kind::kCylinder, OrientedBox{}, cy, {}, {}};
    o.aabb_min = Eigen::Vector3d(cy.center.x() - cy.radius, cy.center.y() - cy.radius, cy.z_min);
    o.aabb_max = Eigen::Vector3d(cy.center.x() + cy.radius, cy.center.y() + cy.radius, cy.z_max);
    obstacles_.push_back(o);
  }
}

bool World::in_bounds(const Eigen::Vector3d& p) const {
  return (p.array() >= bounds_min_.array()).all() && (p.array() <= bounds_max_.array()).all();
}

double World::obstacle_sdf(const Obstacle& o, const Eigen::Vector3d& p) const {
  if (o.kind == Kind::kBox) {
    const double c = std::cos(o.box.yaw), s = std::sin(o.box.yaw);
    const Eigen::Vector3d q =
        to_box_frame(c, s, p - o.box.center).cwiseAbs() - o.box.half_extents;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }
  const Cylinder& cy = o.cylinder;
  const double dr = (p.head<2>() - cy.center).norm() - cy.radius;
  const double dz = std::max(cy.z_min - p.z(), p.z() - cy.z_max);
  return Eigen::Vector2d(dr, dz).cwiseMax(0.0).norm() + std::min(std::max(dr, dz), 0.0);
}

Eigen::Vector3d World::closest_point(const Obstacle& o, const Eigen::Vector3d& p) const {
  // Points inside map to themselves: callers treat a zero distance as contact.
  if (o.kind == Kind::kBox) {
    const double c = std::cos(o.box.yaw), s = std::sin(o.box.yaw);
    const Eigen::Vector3d l = to_box_frame(c, s, p - o.box.center);
    const Eigen::Vector3d cl = l.cwiseMax(-o.box.half_extents).cwiseMin(o.box.half_extents);
    return o.box.center + from_box_frame(c, s, cl);
  }
  const Cylinder& cy = o.cylinder;
  Eigen::Vector2d xy = p.head<2>() - cy.center;
  const double n = xy.norm();
  if (n > cy.radius) xy *= cy.radius / n;
  return {cy.center.x() + xy.x(), cy.center.y() + xy.y(), std::clamp(p.z(), cy.z_min, cy.z_max)};
}

double World::distance(const Eigen::Vector3d& p) const {
  double d = ground_ ? p.z() : kInf;
  for (const auto& o : obstacles_) d = std::min(d, obstacle_sdf(o, p));
  return d;
}

double World::ellipsoid_gap(const Obstacle& o, const Eigen::Vector3d& p,
                            const Eigen::Matrix3d& M) const {
  // Separating-plane iteration: for q the closest obstacle point to x and n = (x - q)/|x - q|,
  // the plane through q with normal n supports the (convex) obstacle, so the gap between it
  // and the ellipsoid's support point s in direction -n is a lower bound on the distance;
  // |s - O| is an upper bound. Moving x to s converges to the closest pair.
  Eigen::Vector3d x = p;
  double best = -kInf;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector3d q = closest_point(o, x);
    const Eigen::Vector3d diff = x - q;
    const double dn = diff.norm();
    if (dn < 1e-9) return std::min(obstacle_sdf(o, x), 0.0);  // a point of the body is inside
    if (it > 0 && dn - best < 1e-3) break;                    // bounds met
    const Eigen::Vector3d n = diff / dn;
    const Eigen::Vector3d mt = M.transpose() * n;
    const Eigen::Vector3d s = p - M * mt / mt.norm();
    best = std::max(best, n.dot(s - q));
    x = s;
  }
  return best;
}

Clearance World::clearance_ellipsoid(const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
                                     double r, double h) const {
  const Eigen::Matrix3d M = R * Eigen::Vector3d(r, r, h).asDiagonal();
  const double rmax = std::max(r, h);
  Clearance out;
  if (ground_) out = {p.z() - M.row(2).norm(), kGroundIndex};  // exact for a plane
  for (size_t i = 0; i < obstacles_.size(); ++i) {
    const Obstacle& o = obstacles_[i];
    // The gap is at least the centre distance minus the largest semi-axis: skip
    // obstacles that cannot beat the current nearest one.
    if (aabb_distance(o.aabb_min, o.aabb_max, p) - rmax >= out.distance) continue;
    if (obstacle_sdf(o, p) - rmax >= out.distance) continue;
    const double gap = ellipsoid_gap(o, p, M);
    if (gap < out.distance) out = {gap, static_cast<int>(i)};
  }
  return out;
}

std::optional<double> World::ray_obstacle(const Obstacle& o, const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& dir, double t_max) const {
  double t0 = -kInf, t1 = kInf;
  if (o.kind == Kind::kBox) {
    const double c = std::cos(o.box.yaw), s = std::sin(o.box.yaw);
    const Eigen::Vector3d ol = to_box_frame(c, s, origin - o.box.center);
    const Eigen::Vector3d dl = to_box_frame(c, s, dir);
    const Eigen::Vector3d& h = o.box.half_extents;
    for (int i = 0; i < 3; ++i)
      if (!slab(ol[i], dl[i], -h[i], h[i], &t0, &t1)) return std::nullopt;
  } else {
    const Cylinder& cy = o.cylinder;
    const Eigen::Vector2d oc = origin.head<2>() - cy.center;
    const Eigen::Vector2d dxy = dir.head<2>();
    const double a = dxy.squaredNorm();
    const double cc = oc.squaredNorm() - cy.radius * cy.radius;
    if (a < 1e-18) {
      if (cc > 0) return std::nullopt;
    } else {
      const double b = oc.dot(dxy);
      const double disc = b * b - a * cc;
      if (disc < 0) return std::nullopt;
      const double sq = std::sqrt(disc);
      t0 = (-b - sq) / a;
      t1 = (-b + sq) / a;
    }
    if (!slab(origin.z(), dir.z(), cy.z_min, cy.z_max, &t0, &t1)) return std::nullopt;
  }
  if (t1 < 0) return std::nullopt;
  const double entry = std::max(t0, 0.0);
  if (entry > t_max) return std::nullopt;
  return entry;
}

std::optional<double> World::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                     double max_range) const {
  double best = kInf;
  if (ground_) {
    if (origin.z() <= 0) {
      best = 0;
    } else if (dir.z() < -1e-12) {
      best = -origin.z() / dir.z();
    }
  }
  for (const auto& o : obstacles_) {
    const double limit = std::min(best, max_range);
    if (aabb_distance(o.aabb_min, o.aabb_max, origin) > limit) continue;
    if (auto t = ray_obstacle(o, origin, dir, limit)) best = std::min(best, *t);
  }
  if (best <= max_range) return best;
  return std::nullopt;
}

void World::render_ranges(const DepthCameraModel& cam, const Eigen::Vector3d& p_ws,
                          const Eigen::Matrix3d& R_ws, std::vector<float>* ranges) const {
  const int W = cam.width, H = cam.height;
  const double fx = 0.5 * W / std::tan(0.5 * cam.fov_h_deg * M_PI / 180.0);
  const double fy = 0.5 * H / std::tan(0.5 * cam.fov_v_deg * M_PI / 180.0);
  const double cx = 0.5 * W, cy = 0.5 * H;
  const double rmax = cam.range_max;
  std::vector<double> best(static_cast<size_t>(W) * H, kInf);
  std::vector<Eigen::Vector3d> dirs(best.size());
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d d_s =
          Eigen::Vector3d(1.0, (cx - (u + 0.5)) / fx, (cy - (v + 0.5)) / fy).normalized();
      dirs[static_cast<size_t>(v) * W + u] = R_ws * d_s;
    }
  }
  if (ground_) {
    for (size_t i = 0; i < dirs.size(); ++i) {
      if (p_ws.z() <= 0) {
        best[i] = 0;
      } else if (dirs[i].z() < -1e-12) {
        const double t = -p_ws.z() / dirs[i].z();
        if (t <= rmax) best[i] = t;
      }
    }
  }
  const Eigen::Matrix3d R_sw = R_ws.transpose();
  for (const auto& o : obstacles_) {
    if (aabb_distance(o.aabb_min, o.aabb_max, p_ws) > rmax) continue;
    // Pixel rectangle covering the projection of the bounding box; the whole image when
    // a corner is at or behind the image plane.
    int u0 = 0, u1 = W - 1, v0 = 0, v1 = H - 1;
    bool all_front = true, all_behind = true;
    double umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner((k & 1) ? o.aabb_max.x() : o.aabb_min.x(),
                                   (k & 2) ? o.aabb_max.y() : o.aabb_min.y(),
                                   (k & 4) ? o.aabb_max.z() : o.aabb_min.z());
      const Eigen::Vector3d c = R_sw * (corner - p_ws);
      if (c.x() > 1e-6) {
        all_behind = false;
        const double u = cx - fx * c.y() / c.x() - 0.5;
        const double vv = cy - fy * c.z() / c.x() - 0.5;
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, vv);
        vmax = std::max(vmax, vv);
      } else {
        all_front = false;
        if (c.x() > -1e-6) all_behind = false;
      }
    }
    if (all_behind) continue;
    if (all_front) {
      if (umax < 0 || vmax < 0 || umin > W - 1 || vmin > H - 1) continue;
      u0 = std::max(0, static_cast<int>(std::floor(umin)));
      u1 = std::min(W - 1, static_cast<int>(std::ceil(umax)));
      v0 = std::max(0, static_cast<int>(std::floor(vmin)));
      v1 = std::min(H - 1, static_cast<int>(std::ceil(vmax)));
    }
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const size_t i = static_cast<size_t>(v) * W + u;
        const double limit = std::min(best[i], rmax);
        if (auto t = ray_obstacle(o, p_ws, dirs[i], limit)) best[i] = *t;
      }
    }
  }
  ranges->resize(best.size());
  for (size_t i = 0; i < best.size(); ++i)
    (*ranges)[i] = best[i] <= rmax ? static_cast<float>(best[i])
                                   : std::numeric_limits<float>::infinity();
}

std::vector<Eigen::Vector3f> World::render_depth(const DepthCameraModel& cam,
                                                 const Eigen::Vector3d& p_ws,
                                                 const Eigen::Matrix3d& R_ws) const {
  std::vector<float> ranges;
  render_ranges(cam, p_ws, R_ws, &ranges);
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(ranges.size());
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const float r = ranges[static_cast<size_t>(v) * cam.width + u];
      if (r >= cam.range_min && r <= cam.range_max)
        pts.push_back((cam.ray(u, v) * static_cast<double>(r)).cast<float>());
    }
  }
  return pts;
}

}  // namespace gust::sim
