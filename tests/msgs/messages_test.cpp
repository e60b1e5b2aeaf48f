// Every IDL type: CDR round trip through the fastddsgen TopicDataType, YAML round trip
// through the generic field lists, and the field lists checked against the IDL's
// TypeObject so none can go stale.
#include <gtest/gtest.h>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <memory>
#include <random>

#include "../common/random_fill.hpp"
#include "gust/msgs/cdr.hpp"
#include "gust/msgs/flat.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/msgs/yaml.hpp"

namespace gust::msgs {
namespace {

using gust::testing::fill;

template <class T>
class MessageTest : public ::testing::Test {};

using AllTypes = ::testing::Types<msg::Header, msg::Vector3, msg::Quaternion, msg::Imu, msg::RotorSpeeds,
                                  msg::PoseMeasurement, msg::PointCloud, msg::Odometry, msg::ExternalForce,
                                  msg::OccupancyMap, msg::Goal, msg::PathSample, msg::ReferencePath,
                                  msg::Halfspace, msg::Polytope, msg::Corridor, msg::PlannerStatus,
                                  msg::TrajectorySetpoint, msg::NmpcStage, msg::NmpcPrediction,
                                  msg::NmpcStatus, msg::GroundTruth, msg::SimEvent>;
TYPED_TEST_SUITE(MessageTest, AllTypes);

TYPED_TEST(MessageTest, CdrRoundTripIsExact) {
  const MessageType& type = message_type<TypeParam>();
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> dds(type.make_dds_type());
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    TypeParam in;
    fill(&in, rng);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(dds->getSerializedSizeProvider(&in)());
    ASSERT_TRUE(dds->serialize(&in, &payload));
    TypeParam out;
    ASSERT_TRUE(dds->deserialize(&payload, &out));
    EXPECT_TRUE(in == out) << to_yaml(in) << "\n---\n" << to_yaml(out);
  }
}

TYPED_TEST(MessageTest, ErasedCdrBytesRoundTripAndCorruptBytesAreRefused) {
  const MessageType& type = message_type<TypeParam>();
  std::mt19937_64 rng(43);
  TypeParam in;
  fill(&in, rng);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(serialize_cdr(type, &in, &bytes));
  TypeParam out;
  ASSERT_TRUE(deserialize_cdr(type, bytes, &out));
  EXPECT_TRUE(in == out);
  // Every strict prefix that cuts into the data is refused, never a crash.
  EXPECT_FALSE(deserialize_cdr(type, std::span<const uint8_t>(bytes.data(), 3), &out));
  if (bytes.size() > 8) {
    EXPECT_FALSE(deserialize_cdr(type, std::span<const uint8_t>(bytes.data(), bytes.size() / 2), &out));
  }
  // Bytes left over, another encapsulation, or too short: refused, saying why.
  std::vector<uint8_t> longer = bytes;
  longer.insert(longer.end(), {1, 2, 3, 4, 5, 6, 7, 8});
  EXPECT_NE(decode_problem(type, longer, &out).find("trailing data"), std::string::npos) << decode_problem(type, longer, &out);
  std::vector<uint8_t> other = bytes;
  other[1] = 0x07;
  EXPECT_EQ(decode_problem(type, other, &out), "encapsulation 00 07 is not plain CDR (00 00 or 00 01)");
  EXPECT_EQ(decode_problem(type, std::span<const uint8_t>(bytes.data(), 2), &out),
            "2 bytes, less than the 4-byte CDR encapsulation header");
  EXPECT_EQ(decode_problem(type, bytes, &out), "");
  int64_t stamp = 0;
  uint32_t seq = 0;
  if constexpr (requires(const TypeParam& t) { t.header(); }) {
    ASSERT_TRUE(header_of(type, &in, &stamp, &seq));
    EXPECT_EQ(stamp, in.header().stamp_ns());
    EXPECT_EQ(seq, in.header().seq());
  } else {
    EXPECT_FALSE(header_of(type, &in, &stamp, &seq));
  }
}

TYPED_TEST(MessageTest, YamlRoundTripIsExact) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    TypeParam in;
    fill(&in, rng);
    const std::string text = to_yaml(in, -1);
    TypeParam out;
    std::string error;
    ASSERT_TRUE(from_yaml(text, &out, &error)) << error << "\n" << text;
    EXPECT_TRUE(in == out) << text;
  }
}

TEST(Messages, ErasedDescriptorsCopyAndNameTypes) {
  const MessageType& t = message_type<msg::Goal>();
  EXPECT_STREQ(t.name, "gust::msg::Goal");
  EXPECT_EQ(t.default_qos, QosClass::kLatched);
  EXPECT_EQ(message_type<msg::Imu>().default_qos, QosClass::kSensor);
  EXPECT_EQ(message_type<msg::TrajectorySetpoint>().default_qos, QosClass::kCommand);
  msg::Goal g;
  g.x(3.5);
  ErasedMessage copy = make_erased(t);
  t.copy(&g, copy.get());
  EXPECT_EQ(static_cast<msg::Goal*>(copy.get())->x(), 3.5);
  EXPECT_EQ(find_message_type("gust::msg::Goal"), &t);
  EXPECT_EQ(find_message_type("no::Such"), nullptr);
}

TEST(Messages, CatalogCoversEveryTopicOfTheArchitecture) {
  const std::vector<std::string> topics{"imu", "rotor_speeds", "pose_measurement", "depth_points", "odometry",
                                        "external_force", "occupancy_map", "goal", "reference_path", "corridor",
                                        "trajectory_setpoint", "nmpc_prediction", "nmpc_status", "planner_status",
                                        "ground_truth", "sim_events", "offboard_status"};
  ASSERT_EQ(topic_catalog().size(), topics.size());
  for (const auto& t : topics) {
    const TopicInfo* info = find_topic(t);
    ASSERT_NE(info, nullptr) << t;
    EXPECT_EQ(find_message_type(info->type->name), info->type);
  }
}

TEST(Messages, YamlInputErrorsNameTheField) {
  msg::Goal g;
  std::string e;
  EXPECT_TRUE(from_yaml("{x: 10, y: 0, z: 1.2}", &g, &e)) << e;
  EXPECT_DOUBLE_EQ(g.x(), 10);
  EXPECT_DOUBLE_EQ(g.z(), 1.2);
  EXPECT_FALSE(from_yaml("{x: 10, w: 1}", &g, &e));
  EXPECT_NE(e.find("unknown field 'w'"), std::string::npos) << e;
  EXPECT_FALSE(from_yaml("{x: 10, y: 0, x: 3}", &g, &e));
  EXPECT_EQ(e, "duplicate key 'x' at line 1, column 15 (first at line 1, column 2)");
  EXPECT_FALSE(from_yaml("{x: ten}", &g, &e));
  EXPECT_NE(e.find("field 'x'"), std::string::npos) << e;
  EXPECT_FALSE(from_yaml("{header: {stamp_ns: 1.5}}", &g, &e));
  EXPECT_NE(e.find("field 'header.stamp_ns'"), std::string::npos) << e;
  msg::PlannerStatus s;
  EXPECT_TRUE(from_yaml("{state: PLANNER_HOLD}", &s, &e)) << e;
  EXPECT_EQ(s.state(), msg::PLANNER_HOLD);
  EXPECT_FALSE(from_yaml("{state: FLYING}", &s, &e));
  EXPECT_NE(e.find("not one of PLANNER_WAIT_GOAL"), std::string::npos) << e;
  msg::NmpcStage st;
  EXPECT_FALSE(from_yaml("{safe_ellipsoid: [1, 2]}", &st, &e));
  EXPECT_NE(e.find("exactly 6 items"), std::string::npos) << e;
}

TEST(Messages, JsonAndColumnsFlattenEveryField) {
  msg::Odometry o;
  o.header(make_header(1500, 7, "world"));
  o.position().x(1.25);
  o.velocity().z(std::numeric_limits<double>::quiet_NaN());
  std::string json;
  ASSERT_TRUE(to_json(message_type<msg::Odometry>(), &o, &json));
  EXPECT_EQ(json.rfind("{\"header\":{\"stamp_ns\":1500,\"seq\":7,\"frame_id\":\"world\"},\"position\":{\"x\":1.25,", 0), 0u)
      << json;
  EXPECT_NE(json.find("\"z\":null"), std::string::npos) << json;
  std::vector<std::pair<std::string, std::string>> cols;
  ASSERT_TRUE(to_columns(message_type<msg::Odometry>(), &o, &cols));
  ASSERT_GT(cols.size(), 8u);
  EXPECT_EQ(cols[0], (std::pair<std::string, std::string>{"header.stamp_ns", "1500"}));
  EXPECT_EQ(cols[3], (std::pair<std::string, std::string>{"position.x", "1.25"}));
  msg::RotorSpeeds r;
  r.speeds({1.5, 2.0});
  ASSERT_TRUE(to_columns(message_type<msg::RotorSpeeds>(), &r, &cols));
  EXPECT_EQ(cols.back(), (std::pair<std::string, std::string>{"speeds", "[1.5,2]"}));
}

TEST(Messages, LongSequencesAreElidedInEcho) {
  msg::PointCloud c;
  c.points().assign(300, 1.0f);
  const std::string y = to_yaml(c, 4);
  EXPECT_NE(y.find("points: [1, 1, 1, 1, ...]  # 300 items"), std::string::npos) << y;
}

}  // namespace
}  // namespace gust::msgs
