#include "gust/frontend/geofence.hpp"

#include <sstream>

#include "gust/core/config.hpp"

namespace gust::frontend {

namespace {
std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}
constexpr double kMaxAbs = 1.0e6;  // m
}  // namespace

bool Geofence::contains(const Eigen::Vector3d& p) const {
  return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
}

std::string Geofence::validate() const {
  if (!min.allFinite() || min.cwiseAbs().maxCoeff() > kMaxAbs)
    return "geofence.min = " + vec(min) + ": must be finite, within +-1e6 m";
  if (!max.allFinite() || max.cwiseAbs().maxCoeff() > kMaxAbs)
    return "geofence.max = " + vec(max) + ": must be finite, within +-1e6 m";
  if (!(max.array() > min.array()).all())
    return "geofence.max = " + vec(max) + ": must be > geofence.min " + vec(min) + " on every axis";
  return "";
}

std::string Geofence::describe() const { return vec(min) + " .. " + vec(max); }

bool FencedChecker::known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const {
  Eigen::Vector3d lo = fence_.min, hi = fence_.max;
  Eigen::Vector3d ilo, ihi;
  if (inner_->known_region(&ilo, &ihi)) {
    lo = lo.cwiseMax(ilo);
    hi = hi.cwiseMin(ihi);
  }
  *min = lo;
  *max = hi;
  return true;
}

Geofence Geofence::load(const ConfigNode& node) {
  Geofence g;
  g.min = node.get<Eigen::Vector3d>("min", g.min);
  g.max = node.get<Eigen::Vector3d>("max", g.max);
  if (const std::string bad = g.validate(); !bad.empty()) {
    const bool min_bad = bad.rfind("geofence.min", 0) == 0;
    node.fail(min_bad ? "min" : "max", bad.substr(bad.find('=') + 2));
  }
  return g;
}

}  // namespace gust::frontend
