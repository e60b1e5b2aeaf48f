// sensor_msgs/PointCloud2 as a depth camera driver (RealSense-style) publishes it: the
// layout checked field by field, then x y z read out. No DDS: the layout and the bytes come
// in as plain data (gust_ros2_bridge's component copies them out of the message).
//
// A layout is accepted when
//   - fields x, y and z are present, once each, FLOAT32 or FLOAT64 with count 1;
//   - every field has a datatype of PointField (INT8 = 1 ... FLOAT64 = 8), count >= 1, a
//     unique name, and lies inside the point (offset + size * count <= point_step);
//   - row_step >= width * point_step, and the data is exactly row_step * height bytes;
// anything else is refused naming the first problem. Other fields (rgb, intensity, ...)
// are skipped; is_bigendian says how the values are stored (both orders are read).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace gust::ros2_bridge {

// sensor_msgs/msg/PointField datatype constants.
enum PointFieldType : uint8_t {
  kInt8 = 1, kUint8 = 2, kInt16 = 3, kUint16 = 4, kInt32 = 5, kUint32 = 6, kFloat32 = 7, kFloat64 = 8
};
// Bytes of one element of `datatype`, 0 for a value that is no PointField datatype.
uint32_t point_field_size(uint8_t datatype);

struct PointFieldSpec {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;
  uint32_t count = 1;
};

struct CloudLayoutSpec {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<PointFieldSpec> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0;
  uint32_t row_step = 0;
  uint64_t data_size = 0;  // bytes in data
};

// Where x y z are in each point.
struct XyzLayout {
  uint32_t offset[3] = {0, 0, 0};
  bool float64[3] = {false, false, false};
  bool big_endian = false;
  uint32_t point_step = 0;
  uint32_t row_step = 0;
  uint32_t width = 0;
  uint32_t height = 0;
};

// nullopt and *problem (e.g. "field 'z' at offset 20 + 4 bytes is outside point_step 16")
// when the layout is not one the rules above accept.
std::optional<XyzLayout> xyz_layout(const CloudLayoutSpec& spec, std::string* problem);

struct DecodedCloud {
  std::vector<float> xyz;  // x y z interleaved, rotated into the output frame
  uint64_t invalid = 0;    // points skipped: a coordinate non-finite or beyond 1e6 m, or all three zero (no return)
};

// Reads every point of `data` (laid out as `layout`, which xyz_layout accepted for exactly
// these bytes), rotates it by `rotation` (cloud frame -> output frame) and keeps the valid
// ones. Never reads outside `data`.
DecodedCloud decode_xyz(const XyzLayout& layout, std::span<const uint8_t> data, const Eigen::Matrix3f& rotation);

}  // namespace gust::ros2_bridge
