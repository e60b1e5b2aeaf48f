#include <gtest/gtest.h>

#include <cmath>

#include "gust/sim/force_field.hpp"

namespace gust::sim {
namespace {

ForceFieldSpec one_zone() {
  ForceFieldSpec s;
  ForceZone z;
  z.name = "wind";
  z.min = {0, -5, 0};
  z.max = {5, 5, 3};
  z.force = {0, 2, 0};
  z.ramp_s = 1.0;
  z.active_from_s = 2.0;
  s.zones.push_back(z);
  return s;
}

TEST(ForceField, ZoneSwitchesOnAtItsTimeRampsInAndIsZeroOutside) {
  ForceField f(one_zone(), 1);
  const Eigen::Vector3d in(2, 0, 1), out(6, 0, 1);
  EXPECT_EQ(f.force(in, from_sec(1.9)), Eigen::Vector3d::Zero());
  EXPECT_NEAR((f.force(in, from_sec(2.5)) - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(f.force(in, from_sec(3.0)), Eigen::Vector3d(0, 2, 0));
  EXPECT_EQ(f.force(in, from_sec(30.0)), Eigen::Vector3d(0, 2, 0));
  EXPECT_EQ(f.force(out, from_sec(30.0)), Eigen::Vector3d::Zero());
  EXPECT_EQ(f.force({5, 5, 3}, from_sec(30.0)), Eigen::Vector3d(0, 2, 0));  // boundary inclusive
  EXPECT_EQ(f.force({2, 0, 3.01}, from_sec(30.0)), Eigen::Vector3d::Zero());
}

TEST(ForceField, WindAndPayloadForceActEverywhere) {
  ForceFieldSpec s = one_zone();
  s.wind_force = {0.5, 0, 0};
  s.payload.force = {0, 0, -1.65};
  ForceField f(s, 1);
  EXPECT_EQ(f.force({100, 0, 1}, 0), Eigen::Vector3d(0.5, 0, -1.65));
  EXPECT_EQ(f.force({2, 0, 1}, from_sec(10)), Eigen::Vector3d(0.5, 2, -1.65));
}

TEST(ForceField, SinusoidalGust) {
  ForceFieldSpec s = one_zone();
  s.zones[0].active_from_s = 0;
  s.zones[0].ramp_s = 0;
  s.zones[0].gust.amplitude = {0, 0.5, 0};
  s.zones[0].gust.frequency_hz = 0.25;
  ForceField f(s, 1);
  EXPECT_NEAR(f.force({1, 0, 1}, from_sec(1.0)).y(), 2.5, 1e-12);  // sin(pi/2)
  EXPECT_NEAR(f.force({1, 0, 1}, from_sec(3.0)).y(), 1.5, 1e-12);
}

TEST(ForceField, TurbulenceHasItsSigmaAndCorrelationTimeAndIsSeeded) {
  ForceFieldSpec s;
  s.wind_gust.turbulence_sigma = {0.4, 0.0, 0.1};
  s.wind_gust.turbulence_tau_s = 0.5;
  ForceField f(s, 7, 10 * kNsPerMs);
  const int n = 200000;  // 2000 s at 10 ms
  std::vector<double> x(n);
  double sz = 0;
  for (int k = 0; k < n; ++k) {
    f.advance(k * 10 * kNsPerMs);
    const Eigen::Vector3d g = f.force({0, 0, 0}, k * 10 * kNsPerMs);
    x[k] = g.x();
    sz += g.z() * g.z();
    EXPECT_EQ(g.y(), 0.0);
  }
  double mean = 0, var = 0, lag = 0;
  for (double v : x) mean += v;
  mean /= n;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= n;
  const int l = 50;  // 0.5 s = tau
  for (int k = 0; k + l < n; ++k) lag += (x[k] - mean) * (x[k + l] - mean);
  lag /= (n - l) * var;
  EXPECT_NEAR(std::sqrt(var), 0.4, 0.03);
  EXPECT_NEAR(std::sqrt(sz / n), 0.1, 0.01);
  EXPECT_NEAR(lag, std::exp(-1.0), 0.05);

  ForceField a(s, 7), b(s, 7), c(s, 8);
  a.advance(from_sec(1.0));
  b.advance(from_sec(0.3));
  b.advance(from_sec(1.0));
  b.advance(from_sec(0.5));  // backwards: no-op
  c.advance(from_sec(1.0));
  EXPECT_EQ(a.force({0, 0, 0}, from_sec(1.0)), b.force({0, 0, 0}, from_sec(1.0)));
  EXPECT_NE(a.force({0, 0, 0}, from_sec(1.0)), c.force({0, 0, 0}, from_sec(1.0)));
}

TEST(ForceField, DerivedSeedsDiffer) {
  EXPECT_NE(derive_seed(1, 1), derive_seed(1, 2));
  EXPECT_NE(derive_seed(1, 1), derive_seed(2, 1));
  EXPECT_EQ(derive_seed(5, 3), derive_seed(5, 3));
}

}  // namespace
}  // namespace gust::sim
