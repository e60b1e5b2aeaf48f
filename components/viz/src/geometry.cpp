#include "gust/viz/geometry.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace gust::viz {

std::optional<PolytopeMesh> polytope_mesh(const std::vector<Halfspace>& halfspaces,
                                          const Eigen::Vector3d& clip_min, const Eigen::Vector3d& clip_max,
                                          std::string* error) {
  const auto fail = [&](const std::string& why) -> std::optional<PolytopeMesh> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (!clip_min.allFinite() || !clip_max.allFinite() || (clip_max.array() <= clip_min.array()).any())
    return fail("clip box is empty or not finite");
  // Unit normals: tolerances below are then in metres.
  std::vector<Eigen::Vector3d> n;
  std::vector<double> b;
  n.reserve(halfspaces.size() + 6);
  b.reserve(halfspaces.size() + 6);
  for (size_t i = 0; i < halfspaces.size(); ++i) {
    const auto& h = halfspaces[i];
    const double len = h.normal.norm();
    if (!h.normal.allFinite() || !std::isfinite(h.offset) || !(len > 1e-12))
      return fail("halfspace " + std::to_string(i) + " has a zero or non-finite normal or offset");
    n.push_back(h.normal / len);
    b.push_back(h.offset / len);
  }
  for (int a = 0; a < 3; ++a) {
    n.push_back(Eigen::Vector3d::Unit(a));
    b.push_back(clip_max[a]);
    n.push_back(-Eigen::Vector3d::Unit(a));
    b.push_back(-clip_min[a]);
  }
  const size_t m = n.size();
  const double scale = std::max(1.0, (clip_max - clip_min).cwiseAbs().maxCoeff());
  const double tol = 1e-9 * scale;
  const double merge = 1e-7 * scale;

  PolytopeMesh mesh;
  for (size_t i = 0; i < m; ++i)
    for (size_t j = i + 1; j < m; ++j)
      for (size_t k = j + 1; k < m; ++k) {
        Eigen::Matrix3d A;
        A.row(0) = n[i].transpose();
        A.row(1) = n[j].transpose();
        A.row(2) = n[k].transpose();
        if (std::abs(A.determinant()) < 1e-10) continue;  // planes do not meet in one point
        const Eigen::Vector3d p = A.partialPivLu().solve(Eigen::Vector3d(b[i], b[j], b[k]));
        bool inside = p.allFinite();
        for (size_t l = 0; inside && l < m; ++l) inside = n[l].dot(p) <= b[l] + tol;
        if (!inside) continue;
        const bool seen = std::any_of(mesh.vertices.begin(), mesh.vertices.end(),
                                      [&](const Eigen::Vector3d& v) { return (v - p).norm() < merge; });
        if (!seen) mesh.vertices.push_back(p);
      }
  if (mesh.vertices.size() < 4) {
    mesh.vertices.clear();
    return mesh;
  }
  const Eigen::Vector3d centroid =
      std::accumulate(mesh.vertices.begin(), mesh.vertices.end(), Eigen::Vector3d(Eigen::Vector3d::Zero())) /
      static_cast<double>(mesh.vertices.size());
  // Zero volume (all vertices on one plane): nothing to draw.
  // (The vertex centroid of a solid polytope is strictly inside every halfspace.)
  bool solid = true;
  for (size_t l = 0; l < m && solid; ++l) solid = n[l].dot(centroid) < b[l] - 10 * merge;
  if (!solid) {
    mesh.vertices.clear();
    return mesh;
  }
  std::vector<bool> plane_done(m, false);
  for (size_t l = 0; l < m; ++l) {
    std::vector<int> on;
    for (size_t v = 0; v < mesh.vertices.size(); ++v)
      if (std::abs(n[l].dot(mesh.vertices[v]) - b[l]) <= 10 * merge) on.push_back(static_cast<int>(v));
    if (on.size() < 3) continue;
    // The same face plane given twice (duplicate halfspaces): draw it once.
    bool duplicate = false;
    for (size_t e = 0; e < l && !duplicate; ++e)
      duplicate = plane_done[e] && n[e].dot(n[l]) > 1 - 1e-12 && std::abs(b[e] - b[l]) <= merge;
    if (duplicate) continue;
    plane_done[l] = true;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const int v : on) c += mesh.vertices[static_cast<size_t>(v)];
    c /= static_cast<double>(on.size());
    const Eigen::Vector3d u = n[l].unitOrthogonal();
    const Eigen::Vector3d w = n[l].cross(u);  // (u, w, n) right-handed: increasing angle is CCW from outside
    std::vector<std::pair<double, int>> order;
    for (const int v : on) {
      const Eigen::Vector3d d = mesh.vertices[static_cast<size_t>(v)] - c;
      order.emplace_back(std::atan2(d.dot(w), d.dot(u)), v);
    }
    std::sort(order.begin(), order.end());
    std::vector<int> face;
    for (const auto& [angle, v] : order) face.push_back(v);
    mesh.faces.push_back(std::move(face));
  }
  return mesh;
}

std::optional<EllipsoidShape> ellipsoid_shape(const Eigen::Vector3d& center, const std::array<double, 6>& q) {
  for (const double x : q)
    if (!std::isfinite(x)) return std::nullopt;
  if (!center.allFinite()) return std::nullopt;
  Eigen::Matrix3d Q;
  Q << q[0], q[1], q[2], q[1], q[3], q[4], q[2], q[4], q[5];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Q);
  if (es.info() != Eigen::Success) return std::nullopt;
  const double floor = -1e-9 * std::max(1e-300, std::abs(Q.trace()));
  const Eigen::Vector3d ev = es.eigenvalues();
  if ((ev.array() < floor).any()) return std::nullopt;
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(2) = -R.col(2);
  EllipsoidShape s;
  s.center = center;
  s.radii = ev.cwiseMax(0.0).cwiseSqrt();
  s.rotation = Eigen::Quaterniond(R).normalized();
  return s;
}

}  // namespace gust::viz
