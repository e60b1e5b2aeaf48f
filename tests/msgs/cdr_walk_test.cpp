// The CDR bounds walk (gust/msgs/cdr_walk.hpp) in front of fastcdr: every real sample
// passes it, in both byte orders; a sequence claiming more elements than the bytes hold is
// refused without building them, naming the field.
#include <gtest/gtest.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <algorithm>
#include <cstring>

#include "gust/msgs/cdr.hpp"
#include "gust/msgs/cdr_walk.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::msgs {
namespace {

msg::Corridor two_polytopes() {
  msg::Corridor c;
  c.path_id(3);
  c.revision(2);
  c.header(make_header(5, 6, "world"));
  for (int p = 0; p < 2; ++p) {
    msg::Polytope poly;
    for (int i = 0; i < 5; ++i) {
      msg::Halfspace h;
      h.normal(to_msg(Eigen::Vector3d::UnitX()));
      h.offset(1.0 + i);
      poly.halfspaces().push_back(h);
    }
    c.polytopes().push_back(poly);
  }
  c.sample_polytope({0, 0, 1, 1, 1});
  return c;
}

TEST(CdrWalk, AcceptsEverySerializedSampleOfEveryType) {
#define GUST_WALK_TYPE(T)                                                              \
  {                                                                                    \
    msg::T m;                                                                          \
    std::vector<uint8_t> bytes;                                                        \
    ASSERT_TRUE(serialize_cdr(message_type<msg::T>(), &m, &bytes));                    \
    EXPECT_EQ(cdr_layout_problem<msg::T>(bytes), "") << #T;                            \
  }
  GUST_MESSAGE_TYPES(GUST_WALK_TYPE)
#undef GUST_WALK_TYPE
  const msg::Corridor c = two_polytopes();
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(serialize_cdr(message_type<msg::Corridor>(), &c, &bytes));
  EXPECT_EQ(cdr_layout_problem<msg::Corridor>(bytes), "");
  msg::Corridor back;
  EXPECT_EQ(decode_problem(message_type<msg::Corridor>(), bytes, &back), "");
  EXPECT_EQ(back.polytopes().size(), 2u);
  msg::PointCloud cloud;
  cloud.header(make_header(1, 2, "sensor"));
  cloud.points({1.f, 2.f, 3.f});
  cloud.width(1);
  cloud.height(1);
  ASSERT_TRUE(serialize_cdr(message_type<msg::PointCloud>(), &cloud, &bytes));
  EXPECT_EQ(cdr_layout_problem<msg::PointCloud>(bytes), "");
}

TEST(CdrWalk, BigEndianSamplesPass) {
  // The same corridor written big endian by hand: encapsulation 00 00.
  const msg::Corridor c = two_polytopes();
  std::vector<char> storage(4096);
  eprosima::fastcdr::FastBuffer buffer(storage.data(), storage.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::BIG_ENDIANNESS, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  c.serialize(cdr);
  const std::vector<uint8_t> bytes(storage.begin(), storage.begin() + static_cast<long>(cdr.getSerializedDataLength()));
  ASSERT_EQ(bytes[1], 0);
  EXPECT_EQ(cdr_layout_problem<msg::Corridor>(bytes), "");
  msg::Corridor back;
  EXPECT_EQ(decode_problem(message_type<msg::Corridor>(), bytes, &back), "");
  EXPECT_EQ(back.polytopes()[1].halfspaces()[4].offset(), 5.0);
}

TEST(CdrWalk, RefusesASequenceLongerThanItsBytesWithoutBuildingIt) {
  const msg::Corridor c = two_polytopes();
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(serialize_cdr(message_type<msg::Corridor>(), &c, &bytes));
  // The first polytope's halfspace count (little endian, right after the polytope
  // count 2: 02 00 00 00 05 00 00 00) claims 200 million.
  const std::vector<uint8_t> counts{2, 0, 0, 0, 5, 0, 0, 0};
  const auto it = std::search(bytes.begin(), bytes.end(), counts.begin(), counts.end());
  ASSERT_NE(it, bytes.end());
  const uint32_t huge = 200'000'000;
  std::memcpy(&*(it + 4), &huge, 4);
  const std::string problem = cdr_layout_problem<msg::Corridor>(bytes);
  EXPECT_NE(problem.find("sequence of 200000000 elements"), std::string::npos) << problem;
  EXPECT_NE(problem.find("polytopes.halfspaces"), std::string::npos) << problem;
  msg::Corridor back;
  EXPECT_NE(decode_problem(message_type<msg::Corridor>(), bytes, &back), "");
  EXPECT_TRUE(back.polytopes().empty());  // nothing was built
}

TEST(CdrWalk, RefusesTruncatedStringsAndArrays) {
  msg::Goal g;
  g.header(make_header(1, 2, "world"));
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(serialize_cdr(message_type<msg::Goal>(), &g, &bytes));
  for (size_t n = 4; n < bytes.size(); ++n) {
    const std::string problem = cdr_layout_problem<msg::Goal>({bytes.data(), n});
    EXPECT_NE(problem, "") << n << " of " << bytes.size() << " bytes";
  }
  EXPECT_EQ(cdr_layout_problem<msg::Goal>({bytes.data(), 3}), "shorter than the 4-byte encapsulation header");
}

}  // namespace
}  // namespace gust::msgs
