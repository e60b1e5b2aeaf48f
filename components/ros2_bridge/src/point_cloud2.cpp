#include "gust/ros2_bridge/point_cloud2.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <set>

namespace gust::ros2_bridge {

uint32_t point_field_size(uint8_t datatype) {
  switch (datatype) {
    case kInt8: case kUint8: return 1;
    case kInt16: case kUint16: return 2;
    case kInt32: case kUint32: case kFloat32: return 4;
    case kFloat64: return 8;
    default: return 0;
  }
}

std::optional<XyzLayout> xyz_layout(const CloudLayoutSpec& s, std::string* problem) {
  const auto refuse = [&](const std::string& why) -> std::optional<XyzLayout> {
    if (problem) *problem = why;
    return std::nullopt;
  };
  XyzLayout out;
  bool found[3] = {false, false, false};
  std::set<std::string> names;
  for (const auto& f : s.fields) {
    const uint32_t size = point_field_size(f.datatype);
    if (size == 0)
      return refuse("field '" + f.name + "' has datatype " + std::to_string(f.datatype) +
                    ", which is none of PointField's (1..8)");
    if (f.count == 0) return refuse("field '" + f.name + "' has count 0");
    if (!names.insert(f.name).second) return refuse("field '" + f.name + "' appears twice");
    const uint64_t end = uint64_t{f.offset} + uint64_t{size} * f.count;
    if (end > s.point_step)
      return refuse("field '" + f.name + "' at offset " + std::to_string(f.offset) + " + " +
                    std::to_string(uint64_t{size} * f.count) + " bytes is outside point_step " +
                    std::to_string(s.point_step));
    const int axis = f.name == "x" ? 0 : f.name == "y" ? 1 : f.name == "z" ? 2 : -1;
    if (axis < 0) continue;
    if (f.datatype != kFloat32 && f.datatype != kFloat64)
      return refuse("field '" + f.name + "' has datatype " + std::to_string(f.datatype) +
                    ": x y z must be FLOAT32 (7) or FLOAT64 (8)");
    if (f.count != 1) return refuse("field '" + f.name + "' has count " + std::to_string(f.count) + ", not 1");
    out.offset[axis] = f.offset;
    out.float64[axis] = f.datatype == kFloat64;
    found[axis] = true;
  }
  for (int axis = 0; axis < 3; ++axis)
    if (!found[axis]) return refuse(std::string("no field '") + "xyz"[axis] + "'");
  const uint64_t row_bytes = uint64_t{s.width} * s.point_step;
  if (s.row_step < row_bytes)
    return refuse("row_step " + std::to_string(s.row_step) + " is less than width " + std::to_string(s.width) +
                  " * point_step " + std::to_string(s.point_step));
  const uint64_t expected = uint64_t{s.row_step} * s.height;
  if (s.data_size != expected)
    return refuse("data has " + std::to_string(s.data_size) + " bytes, row_step " + std::to_string(s.row_step) +
                  " * height " + std::to_string(s.height) + " = " + std::to_string(expected));
  out.big_endian = s.is_bigendian;
  out.point_step = s.point_step;
  out.row_step = s.row_step;
  out.width = s.width;
  out.height = s.height;
  return out;
}

namespace {

constexpr double kMaxCoordinate = 1e6;  // m: beyond it a coordinate is garbage (and a float cannot hold all)

template <class T>
T read_value(const uint8_t* p, bool swap) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// The common case (float32 x y z in the host's byte order, as every x86 / ARM driver sends
// them): no conversions, about 3 ns per point instead of 13.
void decode_native_float32(const XyzLayout& l, std::span<const uint8_t> data, const Eigen::Matrix3f& rotation,
                           DecodedCloud* out) {
  const auto max = static_cast<float>(kMaxCoordinate);
  size_t kept = 0;
  float* xyz = out->xyz.data();
  for (uint32_t row = 0; row < l.height; ++row) {
    const uint64_t row_start = uint64_t{row} * l.row_step;
    for (uint32_t col = 0; col < l.width; ++col) {
      const uint64_t start = row_start + uint64_t{col} * l.point_step;
      if (start + l.point_step > data.size()) break;  // xyz_layout excludes it; never read past
      const uint8_t* point = data.data() + start;
      Eigen::Vector3f p;
      std::memcpy(&p[0], point + l.offset[0], 4);
      std::memcpy(&p[1], point + l.offset[1], 4);
      std::memcpy(&p[2], point + l.offset[2], 4);
      // NaN fails every comparison, so !(|v| <= max) also catches it.
      if (!(std::abs(p[0]) <= max && std::abs(p[1]) <= max && std::abs(p[2]) <= max) ||
          (p[0] == 0 && p[1] == 0 && p[2] == 0)) {
        ++out->invalid;
        continue;
      }
      Eigen::Map<Eigen::Vector3f>(xyz + 3 * kept) = rotation * p;
      ++kept;
    }
  }
  out->xyz.resize(3 * kept);
}

}  // namespace

DecodedCloud decode_xyz(const XyzLayout& l, std::span<const uint8_t> data, const Eigen::Matrix3f& rotation) {
  DecodedCloud out;
  const bool swap = l.big_endian != (std::endian::native == std::endian::big);
  out.xyz.resize(size_t{3} * l.width * l.height);
  if (!swap && !l.float64[0] && !l.float64[1] && !l.float64[2]) {
    decode_native_float32(l, data, rotation, &out);
    return out;
  }
  size_t kept = 0;
  for (uint32_t row = 0; row < l.height; ++row) {
    for (uint32_t col = 0; col < l.width; ++col) {
      const uint64_t start = uint64_t{row} * l.row_step + uint64_t{col} * l.point_step;
      if (start + l.point_step > data.size()) break;  // xyz_layout excludes it; never read past
      const uint8_t* point = data.data() + start;
      Eigen::Vector3d p;
      for (int axis = 0; axis < 3; ++axis)
        p[axis] = l.float64[axis] ? read_value<double>(point + l.offset[axis], swap)
                                  : read_value<float>(point + l.offset[axis], swap);
      if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinate || p.isZero(0.0)) {
        ++out.invalid;
        continue;
      }
      Eigen::Map<Eigen::Vector3f>(out.xyz.data() + 3 * kept) = rotation * p.cast<float>();
      ++kept;
    }
  }
  out.xyz.resize(3 * kept);
  return out;
}

}  // namespace gust::ros2_bridge
