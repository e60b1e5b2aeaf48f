#include "gust/frontend/double_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gust::frontend {

namespace {

struct Sums {
  double a = 0, b = 0, c = 0;  // sum D^2, sum D (v0 + v1), sum (v0^2 + v0 v1 + v1^2)
};

Sums sums(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0, const Eigen::Vector3d& p1,
          const Eigen::Vector3d& v1) {
  const Eigen::Vector3d d = p1 - p0;
  Sums s;
  s.a = d.squaredNorm();
  s.b = d.dot(v0 + v1);
  s.c = v0.squaredNorm() + v0.dot(v1) + v1.squaredNorm();
  return s;
}

double cost_of(const Sums& s, double k, double force_term, double t) {
  const double it = 1.0 / t;
  return ((12.0 * s.a * it - 12.0 * s.b) * it + 4.0 * s.c) * it + k * t - force_term;
}

}  // namespace

double largest_cubic_root(double a, double b, double c) {
  // Depress x = y - a/3: y^3 + p y + q = 0.
  const double a3 = a / 3.0;
  const double p = b - a * a3;
  const double q = 2.0 * a3 * a3 * a3 - a3 * b + c;
  const double disc = 0.25 * q * q + p * p * p / 27.0;
  double y;
  if (disc >= 0) {
    const double s = std::sqrt(disc);
    y = std::cbrt(-0.5 * q + s) + std::cbrt(-0.5 * q - s);
  } else {  // three real roots (p < 0): the trigonometric form, k = 0 is the largest
    const double m = 2.0 * std::sqrt(-p / 3.0);
    const double arg = std::clamp(3.0 * q / (p * m), -1.0, 1.0);
    y = m * std::cos(std::acos(arg) / 3.0);
  }
  double x = y - a3;
  // Newton polish: the closed forms lose digits when terms nearly cancel.
  for (int i = 0; i < 2; ++i) {
    const double f = ((x + a) * x + b) * x + c;
    const double df = (3.0 * x + 2.0 * a) * x + b;
    if (std::abs(df) < 1e-300) break;
    x -= f / df;
  }
  return x;
}

int solve_depressed_quartic(double p, double q, double r, double roots[4]) {
  int n = 0;
  auto quadratic = [&](double bq, double cq) {  // x^2 + bq x + cq = 0
    const double d = bq * bq - 4.0 * cq;
    if (d < 0) return;
    const double s = std::sqrt(d);
    roots[n++] = 0.5 * (-bq + s);
    roots[n++] = 0.5 * (-bq - s);
  };
  const double scale = std::max({1.0, std::abs(p), std::abs(r)});
  if (std::abs(q) <= 1e-14 * scale) {  // biquadratic in y = x^2
    const double d = p * p - 4.0 * r;
    if (d < 0) return 0;
    const double s = std::sqrt(d);
    for (double y : {0.5 * (-p + s), 0.5 * (-p - s)}) {
      if (y < 0) continue;
      roots[n++] = std::sqrt(y);
      roots[n++] = -std::sqrt(y);
    }
    return n;
  }
  // Ferrari: (x^2 + m)^2 = (2m - p) x^2 - q x + (m^2 - r) is a perfect square when
  // q^2 = 4 (2m - p)(m^2 - r); its largest root has 2m - p > 0 for q != 0.
  const double m = largest_cubic_root(-0.5 * p, -r, 0.5 * p * r - 0.125 * q * q);
  const double s2 = 2.0 * m - p;
  if (!(s2 > 0)) return 0;
  const double s = std::sqrt(s2);
  const double h = q / (2.0 * s);
  quadratic(-s, m + h);  // x^2 + m = s x - h
  quadratic(s, m - h);   // x^2 + m = -(s x - h)
  for (int i = 0; i < n; ++i) {
    double& x = roots[i];
    for (int it = 0; it < 2; ++it) {
      const double f = ((x * x + p) * x + q) * x + r;
      const double df = (4.0 * x * x + 2.0 * p) * x + q;
      if (std::abs(df) < 1e-300) break;
      x -= f / df;
    }
  }
  return n;
}

double connection_cost(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                       const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                       const Eigen::Vector3d& b, double rho, double duration) {
  return cost_of(sums(p0, v0, p1, v1), rho + b.squaredNorm(), 2.0 * b.dot(v1 - v0), duration);
}

Connection optimal_connection(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                              const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                              const Eigen::Vector3d& b, double rho) {
  const Sums s = sums(p0, v0, p1, v1);
  const double k = rho + b.squaredNorm();
  const double force_term = 2.0 * b.dot(v1 - v0);
  double roots[4];
  const int n = solve_depressed_quartic(-4.0 * s.c / k, 24.0 * s.b / k, -36.0 * s.a / k, roots);
  Connection best;
  best.cost = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    if (!(roots[i] > kMinConnectionTime)) continue;
    const double j = cost_of(s, k, force_term, roots[i]);
    if (j < best.cost) best = {roots[i], j};
  }
  if (!std::isfinite(best.cost)) {
    // No positive stationary point above the floor: equal states (A = B = C = 0), or
    // rounding; J is then increasing on [floor, inf) or the floor is as good as any.
    best = {kMinConnectionTime, cost_of(s, k, force_term, kMinConnectionTime)};
  }
  best.cost = std::max(best.cost, 0.0);
  return best;
}

Eigen::Matrix<double, 3, 4> connection_cubic(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                                             const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                                             double duration) {
  const double t = duration, t2 = t * t, t3 = t2 * t;
  const Eigen::Vector3d d = p1 - p0;
  Eigen::Matrix<double, 3, 4> c;
  c.col(0) = p0;
  c.col(1) = v0;
  c.col(2) = (3.0 * d - (2.0 * v0 + v1) * t) / t2;
  c.col(3) = ((v0 + v1) * t - 2.0 * d) / t3;
  return c;
}

}  // namespace gust::frontend
