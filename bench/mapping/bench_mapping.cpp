// Mapping benchmark: synthetic depth scans of a cluttered room (seeded, deterministic),
// fed through MapBuilder::insert (validate + range filter + VoxelGrid + discretised
// insertion) and serialize_window. Prints figures; the last stdout line is one JSON object.
// Never passes or fails on time.
//
// insert_mpts_per_s_* counts INPUT points (every pixel of the scan, NaN included) per
// second of the whole insert() pipeline; *_rays_per_s counts the rays cast after the voxel
// filter. latency_ms = cloud in -> insert -> serialize_window bytes out, median.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "gust/mapping/map_builder.hpp"
#include "gust/mapping/occupancy_view.hpp"
#include "gust/mapping/synthetic_depth.hpp"

using namespace gust::mapping;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

std::vector<synthetic::Box> cluttered_room(uint32_t seed) {
  std::vector<synthetic::Box> s{{{-10, -10, -0.1}, {10, 10, 0.0}},   // floor
                                {{-10, -10, 4.0}, {10, 10, 4.1}},    // ceiling
                                {{9.9, -10, 0}, {10, 10, 4}},        {{-10, -10, 0}, {-9.9, 10, 4}},
                                {{-10, 9.9, 0}, {10, 10, 4}},        {{-10, -10, 0}, {10, -9.9, 4}}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-9, 9), half(0.1, 0.6), top(0.5, 4.0), low(0.0, 1.5);
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d c(xy(rng), xy(rng), 0);
    if (std::abs(c.y()) < 1.0) continue;  // keep the flight line clear
    const double hx = half(rng), hy = half(rng);
    const double z0 = (i % 3 == 0) ? low(rng) : 0.0;  // some floating boxes
    s.push_back({{c.x() - hx, c.y() - hy, z0}, {c.x() + hx, c.y() + hy, z0 + top(rng)}});
  }
  return s;
}

Eigen::Isometry3d pose_of(int i, int n) {
  const double s = static_cast<double>(i) / std::max(1, n - 1);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(-7.0 + 14.0 * s, 0.3 * std::sin(6.0 * s), 1.2);
  t.linear() = Eigen::AngleAxisd(0.8 * std::sin(9.0 * s), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return t;
}

struct Scan {
  std::vector<Eigen::Vector3f> points;
  Eigen::Isometry3d pose;
};

std::vector<Scan> render_scans(const std::vector<synthetic::Box>& scene, int w, int h, int n,
                               uint32_t seed) {
  synthetic::DepthCamera cam;
  cam.width = w;
  cam.height = h;
  cam.hfov = 87.0 * M_PI / 180.0;  // a RealSense-class depth camera
  cam.max_depth = 8.0;
  cam.range_noise = 0.01;
  std::mt19937 rng(seed);
  std::vector<Scan> scans;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d p = pose_of(i, n);
    scans.push_back({synthetic::render(scene, cam, p, &rng), p});
  }
  return scans;
}

struct RunFigures {
  double mpts_per_s = 0, rays_per_s = 0, filter_ms = 0, update_ms = 0, insert_ms = 0;
  double latency_ms = 0, latency_p95_ms = 0, serialize_ms = 0, parse_ms = 0;
  // The frontend's parse: unknown voxels up to 0.5 m behind a seen surface made occupied.
  double parse_inferred_ms = 0;
  size_t inferred_voxels = 0;
  double rays_per_scan = 0;
  size_t map_bytes = 0, window_nodes = 0;
};

RunFigures run(const std::vector<Scan>& scans) {
  MapBuilder b(MapBuilderConfig{});
  RunFigures f;
  double total_s = 0;
  size_t points = 0, rays = 0;
  std::vector<double> filt, upd, ins, lat, ser, par, par_inferred;
  const OccupancyPolicy frontend_policy{UnknownPolicy::kFree, UnknownPolicy::kOccupied, 0.5};
  for (size_t i = 0; i < scans.size(); ++i) {
    const auto t0 = Clock::now();
    const InsertSummary s = b.insert(scans[i].points, scans[i].pose, static_cast<int64_t>(i) * 66'000'000);
    const auto t1 = Clock::now();
    const MapSnapshot snap = b.serialize_window(b.vehicle_position());
    const auto t2 = Clock::now();
    const auto view = OccupancyView::parse(snap);
    const auto t3 = Clock::now();
    const auto inferred = OccupancyView::parse(snap, frontend_policy);
    par_inferred.push_back(ms(t3, Clock::now()));
    if (inferred) f.inferred_voxels = inferred->inferred_count();
    if (i % 20 == 0) std::fprintf(stderr, "  scan %zu: %s\n", i, s.brief().c_str());
    if (!s.accepted || !view) std::fprintf(stderr, "scan %zu: %s\n", i, s.brief().c_str());
    total_s += ms(t0, t1) * 1e-3;
    points += s.points_in;
    rays += s.points_after_filter;
    filt.push_back(s.filter_ms);
    upd.push_back(s.update_ms);
    ins.push_back(ms(t0, t1));
    lat.push_back(ms(t0, t2));
    ser.push_back(ms(t1, t2));
    par.push_back(ms(t2, t3));
    f.map_bytes = snap.octomap_binary.size();
    f.window_nodes = snap.node_count;
  }
  f.mpts_per_s = static_cast<double>(points) / total_s * 1e-6;
  f.rays_per_s = static_cast<double>(rays) / total_s * 1e-6;
  f.rays_per_scan = static_cast<double>(rays) / static_cast<double>(scans.size());
  f.filter_ms = median(filt);
  f.update_ms = median(upd);
  f.insert_ms = median(ins);
  f.latency_ms = median(lat);
  f.latency_p95_ms = percentile(lat, 0.95);
  f.serialize_ms = median(ser);
  f.parse_ms = median(par);
  f.parse_inferred_ms = median(par_inferred);
  return f;
}

// Reference: octomap::OcTree::insertPointCloud on the same (range-filtered, world-frame)
// points, plain and discretised. Input points per second, as above.
void octomap_reference(const std::vector<Scan>& scans, double* plain, double* discrete) {
  for (int mode = 0; mode < 2; ++mode) {
    octomap::OcTree t(0.1);
    double secs = 0;
    size_t pts = 0;
    for (const Scan& s : scans) {
      octomap::Pointcloud pc;
      for (const auto& p : s.points) {
        if (!p.allFinite() || p.norm() < 0.1) continue;
        const Eigen::Vector3d w = s.pose * p.cast<double>();
        pc.push_back(static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()));
      }
      const Eigen::Vector3d o = s.pose.translation();
      const auto t0 = Clock::now();
      t.insertPointCloud(pc, octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                              static_cast<float>(o.z())),
                         6.0, false, mode == 1);
      secs += ms(t0, Clock::now()) * 1e-3;
      pts += s.points.size();
    }
    (mode == 0 ? *plain : *discrete) = static_cast<double>(pts) / secs * 1e-6;
  }
}

}  // namespace

int main() {
  const auto start = Clock::now();
  const auto scene = cluttered_room(2024);
  constexpr int kScans = 60;
  std::fprintf(stderr, "gust_bench_mapping: rendering %d scans at 160x120 and 320x240...\n", kScans);
  const auto small = render_scans(scene, 160, 120, kScans, 1);
  const auto large = render_scans(scene, 320, 240, kScans, 2);
  std::fprintf(stderr, "  rendered in %.1f s; inserting...\n", ms(start, Clock::now()) * 1e-3);

  const RunFigures fs = run(small);
  const RunFigures fl = run(large);
  std::fprintf(stderr, "  builder runs done at %.1f s; OctoMap reference...\n", ms(start, Clock::now()) * 1e-3);
  double plain = 0, discrete = 0;
  const std::vector<Scan> ref(large.begin(), large.begin() + 12);
  octomap_reference(ref, &plain, &discrete);

  // Consumer queries on the final 320x240 map.
  MapBuilder b(MapBuilderConfig{});
  for (const Scan& s : large) b.insert(s.points, s.pose, 0);
  const auto view = OccupancyView::parse(b.serialize_window(b.vehicle_position()));
  double inflated_ns = 0, box_us = 0;
  if (view) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    const Eigen::Vector3d c = b.vehicle_position();
    std::vector<Eigen::Vector3d> qs;
    for (int i = 0; i < 200000; ++i) qs.push_back(c + Eigen::Vector3d(5.5 * u(rng), 5.5 * u(rng), 2.5 * u(rng)));
    size_t hits = 0;
    auto t0 = Clock::now();
    for (const auto& q : qs) hits += view->is_occupied_inflated(q, 0.3);
    inflated_ns = ms(t0, Clock::now()) * 1e6 / static_cast<double>(qs.size());
    size_t found = 0;
    t0 = Clock::now();
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d m = qs[static_cast<size_t>(i)];
      found += view->occupied_centers_in_box(m - Eigen::Vector3d(1, 1, 0.5), m + Eigen::Vector3d(1, 1, 0.5)).size();
    }
    box_us = ms(t0, Clock::now()) * 1e3 / 2000.0;
    std::printf("queries: inflated r=0.3 m %.0f ns (%zu of %zu hit), 2x2x1 m box %.1f us (%zu voxels)\n",
                inflated_ns, hits, qs.size(), box_us, found);
  }

  auto line = [](const char* name, const RunFigures& f) {
    std::printf("%s: %.2f Mpts/s input (%.2f M rays/s, %.0f rays/scan after filter); insert median "
                "%.2f ms (filter %.2f, update %.2f); serialize %.2f ms; parse %.2f ms (%.2f ms inferring %zu "
                "hidden voxels); latency median "
                "%.2f ms, p95 %.2f ms; window %zu nodes, %zu bytes\n",
                name, f.mpts_per_s, f.rays_per_s, f.rays_per_scan, f.insert_ms, f.filter_ms, f.update_ms,
                f.serialize_ms, f.parse_ms, f.parse_inferred_ms, f.inferred_voxels, f.latency_ms, f.latency_p95_ms, f.window_nodes, f.map_bytes);
  };
  line("160x120", fs);
  line("320x240", fl);
  std::printf("octomap insertPointCloud reference (same clouds, 320x240): plain %.2f Mpts/s, discretised %.2f Mpts/s\n",
              plain, discrete);
  std::printf(
      "{\"insert_mpts_per_s\": %.3f, \"insert_mpts_per_s_160x120\": %.3f, \"insert_mpts_per_s_320x240\": %.3f, "
      "\"insert_rays_per_s_320x240\": %.3f, \"latency_ms\": %.3f, \"latency_p95_ms\": %.3f, "
      "\"insert_ms_320x240\": %.3f, \"serialize_ms\": %.3f, \"view_parse_ms\": %.3f, "
      "\"view_parse_inferred_ms\": %.3f, \"inferred_voxels\": %zu, \"map_bytes\": %zu, "
      "\"octomap_plain_mpts_per_s\": %.3f, \"octomap_discrete_mpts_per_s\": %.3f, "
      "\"inflated_query_ns\": %.1f, \"box_query_us\": %.2f, \"scans\": %d, \"count\": \"input points\"}\n",
      fl.mpts_per_s, fs.mpts_per_s, fl.mpts_per_s, fl.rays_per_s, fl.latency_ms, fl.latency_p95_ms, fl.insert_ms,
      fl.serialize_ms, fl.parse_ms, fl.parse_inferred_ms, fl.inferred_voxels, fl.map_bytes, plain, discrete, inflated_ns, box_us, kScans);
  std::fprintf(stderr, "  total %.1f s\n", ms(start, Clock::now()) * 1e-3);
  return 0;
}
