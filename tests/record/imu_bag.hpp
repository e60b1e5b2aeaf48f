// Test helper: a small recording of imu samples made by hand.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/record/bag.hpp"

namespace gust::record::testing {

// n imu samples at 10 ms (receive time = stamp = 10 ms * (i + 1), seq i, linear
// acceleration x = i), start_ns 0; the rows listed in `garbage` (0-based) hold those
// bytes instead of the sample. The file is closed (complete) on return.
inline void write_imu_bag(const std::string& path, int n, const std::map<int, std::vector<uint8_t>>& garbage = {}) {
  BagWriterOptions wo;
  wo.start_ns = 0;
  BagWriter w(path, wo);
  const MessageType& type = message_type<msg::Imu>();
  const int64_t t = w.add_topic("imu", type.name, "sensor");
  for (int i = 0; i < n; ++i) {
    msg::Imu m;
    m.header(msgs::make_header(10 * kNsPerMs * (i + 1), static_cast<uint32_t>(i), "body"));
    m.linear_acceleration().x(i);
    std::vector<uint8_t> bytes;
    EXPECT_TRUE(msgs::serialize_cdr(type, &m, &bytes));
    if (auto it = garbage.find(i); it != garbage.end()) bytes = it->second;
    w.write(t, m.header().stamp_ns(), m.header().stamp_ns(), m.header().seq(), bytes);
  }
  w.close();
}

}  // namespace gust::record::testing
