#include "gust/corridor/convex_polyhedron.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace gust::corridor {

namespace {

// Vertices within this of a clipping plane count as on it; a vertex must be this far
// outside before a halfspace counts as cutting anything.
constexpr double kOnPlane = 1e-10;
constexpr double kSameVertex = 1e-9;

double polygon_area(const std::vector<Eigen::Vector3d>& loop) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (size_t i = 1; i + 1 < loop.size(); ++i) s += (loop[i] - loop[0]).cross(loop[i + 1] - loop[0]);
  return 0.5 * s.norm();
}

double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

}  // namespace

ConvexPolyhedron ConvexPolyhedron::from_halfspaces(const HalfspaceNormals& normals,
                                                    const Eigen::VectorXd& offsets, double bound) {
  ConvexPolyhedron poly;
  const double h = bound;
  // Cube faces, each loop counter-clockwise seen from outside.
  const auto v = [h](int sx, int sy, int sz) { return Eigen::Vector3d(sx * h, sy * h, sz * h); };
  poly.faces_ = {
      {-1, {v(1, -1, -1), v(1, 1, -1), v(1, 1, 1), v(1, -1, 1)}},
      {-1, {v(-1, -1, -1), v(-1, -1, 1), v(-1, 1, 1), v(-1, 1, -1)}},
      {-1, {v(-1, 1, -1), v(-1, 1, 1), v(1, 1, 1), v(1, 1, -1)}},
      {-1, {v(-1, -1, -1), v(1, -1, -1), v(1, -1, 1), v(-1, -1, 1)}},
      {-1, {v(-1, -1, 1), v(1, -1, 1), v(1, 1, 1), v(-1, 1, 1)}},
      {-1, {v(-1, -1, -1), v(-1, 1, -1), v(1, 1, -1), v(1, -1, -1)}},
  };
  const int m = static_cast<int>(offsets.size());
  for (int i = 0; i < m && !poly.faces_.empty(); ++i) {
    const Eigen::Vector3d a = normals.row(i).transpose();
    const double n = a.norm();
    if (!(n > 0) || !std::isfinite(offsets(i))) continue;
    poly.clip(a / n, offsets(i) / n, i);
  }
  poly.facet_.assign(static_cast<size_t>(m), false);
  // Any face left with area counts: dropping a halfspace whose face is tiny but not empty
  // could add a long thin tip, while keeping a needless one costs nothing.
  for (const Face& f : poly.faces_)
    if (f.halfspace >= 0 && polygon_area(f.loop) > 1e-18) poly.facet_[static_cast<size_t>(f.halfspace)] = true;
  return poly;
}

void ConvexPolyhedron::clip(const Eigen::Vector3d& a, double b, int halfspace) {
  bool cuts = false;
  bool keeps = false;
  for (const Face& f : faces_)
    for (const Eigen::Vector3d& p : f.loop) {
      const double s = a.dot(p) - b;
      cuts |= s > kOnPlane;
      keeps |= s < -kOnPlane;
    }
  if (!cuts) return;  // redundant so far
  if (!keeps) {       // everything on or beyond the plane: at most a flat remainder
    faces_.clear();
    return;
  }
  // Scratch reused across calls (one polyhedron is clipped many times per build): the
  // faces are cut in place, so a clip allocates only the new cap's loop.
  thread_local std::vector<Eigen::Vector3d> cap, loop;
  thread_local std::vector<double> s;
  thread_local std::vector<std::pair<double, Eigen::Vector3d>> ang;
  cap.clear();
  for (Face& f : faces_) {
    const size_t n = f.loop.size();
    s.resize(n);
    bool any_out = false;
    for (size_t k = 0; k < n; ++k) {
      s[k] = a.dot(f.loop[k]) - b;
      any_out |= s[k] > kOnPlane;
    }
    if (!any_out) {
      for (size_t k = 0; k < n; ++k)
        if (s[k] >= -kOnPlane) cap.push_back(f.loop[k]);
      continue;
    }
    loop.clear();
    for (size_t k = 0; k < n; ++k) {
      const size_t j = (k + 1) % n;
      const bool in_k = s[k] <= kOnPlane;
      if (in_k) {
        loop.push_back(f.loop[k]);
        if (s[k] >= -kOnPlane) cap.push_back(f.loop[k]);
      }
      if ((s[k] < -kOnPlane && s[j] > kOnPlane) || (s[k] > kOnPlane && s[j] < -kOnPlane)) {
        const double t = s[k] / (s[k] - s[j]);
        const Eigen::Vector3d q = f.loop[k] + t * (f.loop[j] - f.loop[k]);
        loop.push_back(q);
        cap.push_back(q);
      }
    }
    f.loop.swap(loop);  // the old loop's storage becomes the next scratch
  }
  faces_.erase(std::remove_if(faces_.begin(), faces_.end(), [](const Face& f) { return f.loop.size() < 3; }),
               faces_.end());
  // Cap polygon: unique points on the plane, ordered by angle around their centroid.
  size_t n_uniq = 0;
  for (const Eigen::Vector3d& p : cap) {
    bool dup = false;
    for (size_t q = 0; q < n_uniq && !dup; ++q) dup = (p - cap[q]).squaredNorm() < kSameVertex * kSameVertex;
    if (!dup) cap[n_uniq++] = p;
  }
  cap.resize(n_uniq);
  if (cap.size() >= 3) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : cap) c += p;
    c /= static_cast<double>(cap.size());
    const Eigen::Vector3d helper =
        std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = a.cross(helper).normalized();
    const Eigen::Vector3d w = a.cross(u);  // u x w = a: increasing angle is CCW from outside
    ang.clear();
    for (const Eigen::Vector3d& p : cap) ang.emplace_back(std::atan2((p - c).dot(w), (p - c).dot(u)), p);
    std::sort(ang.begin(), ang.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    Face capf{halfspace, {}};
    capf.loop.reserve(ang.size());
    for (const auto& e : ang) capf.loop.push_back(e.second);
    faces_.push_back(std::move(capf));
  }
}

bool ConvexPolyhedron::bounded() const {
  if (faces_.empty()) return true;
  for (const Face& f : faces_)
    if (f.halfspace < 0) return false;
  return true;
}

double ConvexPolyhedron::volume() const {
  if (faces_.empty()) return 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  size_t n = 0;
  for (const Face& f : faces_)
    for (const Eigen::Vector3d& p : f.loop) {
      c += p;
      ++n;
    }
  c /= static_cast<double>(n);
  double v = 0.0;
  for (const Face& f : faces_)
    for (size_t i = 1; i + 1 < f.loop.size(); ++i)
      v += std::abs((f.loop[0] - c).dot((f.loop[i] - c).cross(f.loop[i + 1] - c))) / 6.0;
  return v;
}

std::vector<Eigen::Vector3d> ConvexPolyhedron::vertices() const {
  std::vector<Eigen::Vector3d> out;
  for (const Face& f : faces_)
    for (const Eigen::Vector3d& p : f.loop) {
      bool dup = false;
      for (const Eigen::Vector3d& q : out) dup |= (p - q).squaredNorm() < kSameVertex * kSameVertex;
      if (!dup) out.push_back(p);
    }
  return out;
}

double ConvexPolyhedron::distance(const Eigen::Vector3d& p) const {
  if (faces_.empty()) return std::numeric_limits<double>::infinity();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  size_t count = 0;
  for (const Face& f : faces_)
    for (const Eigen::Vector3d& v : f.loop) {
      c += v;
      ++count;
    }
  c /= static_cast<double>(count);
  double best = std::numeric_limits<double>::infinity();
  bool outside = false;
  for (const Face& f : faces_) {
    const size_t n = f.loop.size();
    // Normal in the loop's own orientation (the polygon test needs it), then outward.
    Eigen::Vector3d loop_n = Eigen::Vector3d::Zero();
    for (size_t i = 1; i + 1 < n; ++i) loop_n += (f.loop[i] - f.loop[0]).cross(f.loop[i + 1] - f.loop[0]);
    if (!(loop_n.norm() > 0)) continue;
    loop_n.normalize();
    const Eigen::Vector3d out_n = loop_n.dot(c - f.loop[0]) < 0 ? loop_n : Eigen::Vector3d(-loop_n);
    const double sd = out_n.dot(p - f.loop[0]);
    if (sd <= 0) continue;
    outside = true;
    // Projection inside the polygon: the plane distance; else the nearest edge.
    const Eigen::Vector3d q = p - sd * out_n;
    bool inside = true;
    for (size_t i = 0; i < n && inside; ++i) {
      const Eigen::Vector3d& v0 = f.loop[i];
      const Eigen::Vector3d& v1 = f.loop[(i + 1) % n];
      inside = loop_n.dot((v1 - v0).cross(q - v0)) >= -1e-12;
    }
    double d = sd;
    if (!inside) {
      d = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < n; ++i) d = std::min(d, segment_distance(p, f.loop[i], f.loop[(i + 1) % n]));
    }
    best = std::min(best, d);
  }
  return outside ? best : 0.0;
}

}  // namespace gust::corridor
