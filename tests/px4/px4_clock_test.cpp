// gust/px4/px4_clock.hpp: PX4's us-since-boot stamps mapped to Gust time from the data.
#include "gust/px4/px4_clock.hpp"

#include <gtest/gtest.h>

namespace gust::px4 {
namespace {

constexpr TimeNs kBoot = 1'700'000'000 * kNsPerSec;  // Gust time of PX4's boot

TEST(Px4Clock, LearnsTheOffsetFromTheLeastDelayedSample) {
  Px4Clock clock;
  // PX4 time 10 s, received 3 ms later; then 10.01 s received 1 ms later.
  ASSERT_TRUE(clock.observe(10'000'000, kBoot + 10 * kNsPerSec + 3 * kNsPerMs));
  EXPECT_EQ(clock.offset(), kBoot + 3 * kNsPerMs);
  const auto t = clock.observe(10'010'000, kBoot + 10'011 * kNsPerMs);
  ASSERT_TRUE(t);
  EXPECT_EQ(clock.offset(), kBoot + 1 * kNsPerMs) << "the smaller delay wins";
  EXPECT_EQ(*t, kBoot + 10'011 * kNsPerMs);
  // A later, slower sample does not move it (beyond the drift allowance).
  ASSERT_TRUE(clock.observe(10'020'000, kBoot + 10'030 * kNsPerMs));
  EXPECT_LT(clock.offset(), kBoot + 1 * kNsPerMs + 10'000);
  EXPECT_EQ(*clock.to_gust(11'000'000), 11 * kNsPerSec + clock.offset());
  EXPECT_EQ(clock.to_px4_us(11 * kNsPerSec + clock.offset()), 11'000'000u);
}

TEST(Px4Clock, RefusesZeroAndStampsFarOffTheClock) {
  Px4Clock clock;
  std::string why;
  EXPECT_FALSE(clock.observe(0, kBoot, &why));
  EXPECT_NE(why.find("not a PX4 time"), std::string::npos) << why;
  EXPECT_EQ(clock.to_px4_us(kBoot), 0u) << "unknown before the first sample";
  ASSERT_TRUE(clock.observe(5'000'000, kBoot + 5 * kNsPerSec));
  EXPECT_FALSE(clock.observe(4'000'000, kBoot + 5'010 * kNsPerMs, &why)) << "a stamp 1 s old";
  EXPECT_NE(why.find("off PX4's clock"), std::string::npos) << why;
  EXPECT_FALSE(clock.observe(9'000'000, kBoot + 5'020 * kNsPerMs)) << "a stamp 4 s ahead";
  EXPECT_TRUE(clock.observe(5'030'000, kBoot + 5'030 * kNsPerMs));
}

TEST(Px4Clock, ARebootedPx4IsRelearnedAfterConsistentSamples) {
  Px4ClockOptions o;
  o.relearn_after = 5;
  Px4Clock clock(o);
  ASSERT_TRUE(clock.observe(100'000'000, kBoot + 100 * kNsPerSec));
  // PX4 reboots at Gust time kBoot + 101 s: its stamps restart near 0.
  const TimeNs reboot = kBoot + 101 * kNsPerSec;
  for (int i = 1; i < 5; ++i)
    EXPECT_FALSE(clock.observe(static_cast<uint64_t>(i) * 10'000, reboot + i * 10 * kNsPerMs)) << i;
  const auto t = clock.observe(50'000, reboot + 50 * kNsPerMs);
  ASSERT_TRUE(t);
  EXPECT_EQ(clock.offset(), reboot);
  EXPECT_EQ(clock.relearned(), 1u);
}

TEST(Px4Clock, OptionsAreValidated) {
  Px4ClockOptions o;
  EXPECT_EQ(o.validate(), "");
  o.max_jump_s = 0;
  EXPECT_EQ(o.validate(), "max_jump_s = 0: must be in (0, 60]");
}

}  // namespace
}  // namespace gust::px4
