// The octree binary decoder of occupancy_map consumers (frontend, corridor, viz): the
// window and resolution of the message, the OctoMap stream, decoded by
// mapping::OccupancyView::parse with its bounds and depth checks, then queried as the
// planners query it. The contract is nullopt with an error; a throw is a finding.
#include <cmath>
#include <cstring>

#include "fuzz/entries.hpp"
#include "gust/mapping/occupancy_view.hpp"

namespace gust::fuzz {

namespace {
constexpr size_t kHeaderBytes = 7 * sizeof(double);

double read_double(const uint8_t* p) {
  double v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
}  // namespace

std::string run_octree(std::span<const uint8_t> bytes) {
  if (bytes.size() < kHeaderBytes) return "shorter than the 56-byte window header";
  const double resolution = read_double(bytes.data());
  const Eigen::Vector3d lo(read_double(bytes.data() + 8), read_double(bytes.data() + 16), read_double(bytes.data() + 24));
  const Eigen::Vector3d hi(read_double(bytes.data() + 32), read_double(bytes.data() + 40), read_double(bytes.data() + 48));
  // The consumers' own guard before parse (corridor_component.cpp, frontend_component.cpp).
  if (!std::isfinite(resolution) || !lo.allFinite() || !hi.allFinite()) return "non-finite resolution or bounds";
  std::string error;
  const auto view = mapping::OccupancyView::parse(bytes.subspan(kHeaderBytes), resolution, lo, hi, {}, &error);
  if (!view) return error.empty() ? "parse failed without a reason" : error;
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  (void)view->state(mid);
  (void)view->is_occupied(mid);
  (void)view->is_occupied_inflated(mid, 0.3);
  (void)view->distance_to_nearest(mid, 0.5);
  (void)view->occupied_centers_in_box(mid - Eigen::Vector3d::Constant(0.5), mid + Eigen::Vector3d::Constant(0.5));
  return {};
}

int fuzz_octree(const uint8_t* data, size_t size) {
  (void)run_octree({data, size});
  return 0;
}

}  // namespace gust::fuzz
