#include <gtest/gtest.h>

#include "gust/core/dead_band.hpp"

namespace gust {
namespace {

TEST(ForceDeadBand, TurnsOnAtTheBandAndOffOnlyBelowTheRelease) {
  ForceDeadBand band(0.5, 0.25);
  EXPECT_EQ(band.apply({0.49, -0.3, 0.0}), Eigen::Vector3d::Zero());
  EXPECT_EQ(band.apply({0.5, -0.3, 0.0}), Eigen::Vector3d(0.5, 0, 0));
  // Flicker around the edge: stays on, passing the raw value.
  EXPECT_EQ(band.apply({0.45, 0.0, 0.0}), Eigen::Vector3d(0.45, 0, 0));
  EXPECT_EQ(band.apply({0.26, 0.0, 0.0}), Eigen::Vector3d(0.26, 0, 0));
  // Below the release (0.25): off, and needs the full band again.
  EXPECT_EQ(band.apply({0.24, 0.0, 0.0}), Eigen::Vector3d::Zero());
  EXPECT_EQ(band.apply({0.45, 0.0, 0.0}), Eigen::Vector3d::Zero());
  // Axes are independent, sign does not matter.
  EXPECT_EQ(band.apply({0.0, -2.0, 0.7}), Eigen::Vector3d(0, -2.0, 0.7));
  EXPECT_EQ(band.apply({0.0, -0.3, 0.1}), Eigen::Vector3d(0, -0.3, 0));
  band.reset();
  EXPECT_EQ(band.apply({0.0, -0.3, 0.0}), Eigen::Vector3d::Zero());
}

TEST(ForceDeadBand, ZeroBandPassesEverythingAndZeroHysteresisIsAPlainBand) {
  ForceDeadBand none(0.0, 0.0);
  EXPECT_EQ(none.apply({1e-9, -1e-9, 0.0}), Eigen::Vector3d(1e-9, -1e-9, 0.0));
  ForceDeadBand plain(0.5, 0.0);
  EXPECT_EQ(plain.apply({0.6, 0, 0}), Eigen::Vector3d(0.6, 0, 0));
  EXPECT_EQ(plain.apply({0.49, 0, 0}), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace gust
