// gust_bench_corridor: one polytope per seed segment on seeded forest clouds of 64k, 128k
// and 268k points, default options against a 4-iteration FIRI-style reference run
// (PolytopeOptions::firi_reference(4)) on exactly the same inputs. Times include the crop
// from the PointGrid; each seed is timed kRepeats times and the fastest run counts (the
// bench shares its cores). Every polytope is checked: seed inside, no inflated point
// inside. Also: a whole corridor along a free lane through a forest of each size.
//
//   gust_bench_corridor [--seeds N] [--dump DIR] [variant of the default: --iterations N,
//     --convergence X, --thin | --clearance, --mvie (classic FIRI rounds), --powers P,P,..]
// --dump DIR writes cloud_<size>.xyz (x y z per line) and seeds_<size>.csv (seed segment,
// local box, inflation radius) so any other method can run on the same inputs.
// Last stdout line: one JSON object.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "gust/corridor/convex_polyhedron.hpp"
#include "gust/corridor/corridor_builder.hpp"
#include "gust/corridor/point_grid.hpp"
#include "gust/corridor/polytope_builder.hpp"
#include "gust/corridor/synthetic_forest.hpp"

using namespace gust::corridor;
using Clock = std::chrono::steady_clock;

namespace {

struct Seed {
  Eigen::Vector3d s, e;
};

double seg_dist(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Random 1 m segments at flight height with >= r + 0.1 m clearance.
std::vector<Seed> make_seeds(const PointGrid& grid, const ForestOptions& f, double r, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Seed> out;
  std::vector<Eigen::Vector3d> near;
  for (int tries = 0; static_cast<int>(out.size()) < n && tries < 100 * n; ++tries) {
    const Eigen::Vector3d s(2 + u01(rng) * (f.size.x() - 4), 2 + u01(rng) * (f.size.y() - 4), 1.0 + u01(rng));
    const double yaw = 2 * std::numbers::pi * u01(rng), pitch = (u01(rng) - 0.5) * 0.5;
    const Eigen::Vector3d e =
        s + Eigen::Vector3d(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), std::sin(pitch));
    const Eigen::Vector3d m = Eigen::Vector3d::Constant(r + 0.1);
    near.clear();
    grid.crop(s.cwiseMin(e) - m, s.cwiseMax(e) + m, &near);
    bool free = true;
    for (const Eigen::Vector3d& p : near) free = free && seg_dist(p, s, e) >= r + 0.1;
    if (free) out.push_back({s, e});
  }
  return out;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = static_cast<size_t>(std::min<double>(static_cast<double>(v.size() - 1), q * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

constexpr int kRepeats = 3;

struct Figures {
  std::vector<double> us, volume, halfspaces, points, iterations, crop, sep, mvie, reduce, newton;
  int failures = 0, violations = 0, seed_outside = 0, cap_exceeded = 0;
};

// Checks one polytope against every point of its local box (points outside the box are
// at least r from the polytope by construction); counts points closer than r.
int violations(const Polytope& P, const PointGrid& grid, const Eigen::Vector3d& half, double r,
               std::vector<Eigen::Vector3d>* scratch) {
  scratch->clear();
  grid.crop(P.seed_start.cwiseMin(P.seed_end) - half - Eigen::Vector3d::Constant(1e-6),
            P.seed_start.cwiseMax(P.seed_end) + half + Eigen::Vector3d::Constant(1e-6), scratch);
  const ConvexPolyhedron poly = ConvexPolyhedron::from_halfspaces(P.normals, P.offsets);
  int bad = 0;
  for (const Eigen::Vector3d& p : *scratch) {
    if ((P.normals * p - P.offsets).maxCoeff() >= r - 1e-9) continue;  // one halfspace suffices
    if (poly.distance(p) < r - 1e-9) ++bad;
  }
  return bad;
}

Figures run(const PolytopeOptions& opt, const PointGrid& grid, const std::vector<Seed>& seeds, bool check) {
  PolytopeBuilder builder(opt);
  Figures f;
  Polytope P;
  PolytopeSummary sum;
  for (size_t i = 0; i < std::min<size_t>(seeds.size(), 20); ++i) builder.build(grid, seeds[i].s, seeds[i].e, &P, &sum);
  std::vector<Eigen::Vector3d> scratch;
  for (const Seed& sd : seeds) {
    // Best of kRepeats: the machine is shared, and a preempted run measures the scheduler.
    double us = 1e300;
    bool ok = false;
    for (int rep = 0; rep < kRepeats; ++rep) {
      const auto t0 = Clock::now();
      ok = builder.build(grid, sd.s, sd.e, &P, &sum);
      us = std::min(us, std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    if (!ok) {
      ++f.failures;
      continue;
    }
    f.us.push_back(us);
    f.volume.push_back(P.volume_m3);
    f.halfspaces.push_back(P.size());
    f.points.push_back(static_cast<double>(sum.points_in_box));
    f.iterations.push_back(sum.iterations_used);
    f.crop.push_back(sum.crop_us);
    f.sep.push_back(sum.separation_us);
    f.mvie.push_back(sum.mvie_us);
    f.reduce.push_back(sum.reduce_us);
    f.newton.push_back(sum.mvie_solves > 0 ? static_cast<double>(sum.mvie_newton_steps) / sum.mvie_solves : 0.0);
    f.cap_exceeded += sum.cap_exceeded ? 1 : 0;
    if (check) {
      f.violations += violations(P, grid, opt.box_half_extent, opt.inflation_radius, &scratch);
      if (!P.contains(sd.s, 0.0) || !P.contains(sd.e, 0.0)) ++f.seed_outside;
    }
  }
  return f;
}

struct CorridorFigures {
  double ms = 0, length = 0;
  int polytopes = 0;
  bool ok = false;
  std::string message;
};

// A wavy 40 m lane at 0.1 m sample spacing through a forest of the same size class.
CorridorFigures corridor_run(size_t points, uint64_t seed) {
  std::vector<Eigen::Vector3d> lane;
  for (double x = 2.0; x <= 38.0 + 1e-9; x += 0.1)
    lane.emplace_back(x, 20.0 + 4.0 * std::sin(x / 5.0), 1.5 + 0.3 * std::sin(x / 3.0));
  ForestOptions fo;
  fo.seed = seed;
  fo.target_points = points;
  fo.lane = lane;
  fo.lane_clearance = 0.8;
  const Forest forest = make_forest(fo);
  const PointGrid grid(forest.points, CorridorOptions{}.grid_cell);
  CorridorOptions co;
  co.polytope.inflation_radius = 0.3;  // as the rest of the bench (kBenchInflation)
  CorridorBuilder builder{co};
  CorridorFigures f;
  f.ms = 1e300;
  Corridor c;
  CorridorSummary sum;
  for (int rep = 0; rep < kRepeats; ++rep) {
    const auto t0 = Clock::now();
    f.ok = builder.build(lane, grid, &c, &sum);
    f.ms = std::min(f.ms, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  f.polytopes = sum.polytopes;
  f.length = sum.path_length_m;
  f.message = sum.message;
  return f;
}

void write_dump(const std::string& dir, const std::string& tag, const std::vector<Eigen::Vector3d>& cloud,
                const std::vector<Seed>& seeds, const PolytopeOptions& opt) {
  std::filesystem::create_directories(dir);
  std::ofstream c(dir + "/cloud_" + tag + ".xyz");
  char buf[128];
  for (const Eigen::Vector3d& p : cloud) {
    std::snprintf(buf, sizeof(buf), "%.4f %.4f %.4f\n", p.x(), p.y(), p.z());
    c << buf;
  }
  std::ofstream s(dir + "/seeds_" + tag + ".csv");
  s << "start_x,start_y,start_z,end_x,end_y,end_z,box_min_x,box_min_y,box_min_z,box_max_x,box_max_y,box_max_z,"
       "inflation_radius\n";
  for (const Seed& sd : seeds) {
    const Eigen::Vector3d lo = sd.s.cwiseMin(sd.e) - opt.box_half_extent;
    const Eigen::Vector3d hi = sd.s.cwiseMax(sd.e) + opt.box_half_extent;
    std::snprintf(buf, sizeof(buf), "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,", sd.s.x(), sd.s.y(), sd.s.z(), sd.e.x(),
                  sd.e.y(), sd.e.z());
    s << buf;
    std::snprintf(buf, sizeof(buf), "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f\n", lo.x(), lo.y(), lo.z(), hi.x(), hi.y(),
                  hi.z(), opt.inflation_radius);
    s << buf;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string dump;
  int n_seeds = 200;
  // The bench's inputs and the anchors' figures it is compared with (issue 21) use an
  // inflation radius of 0.3 m, the corridor's default until the body was no longer
  // counted twice (corridor and NMPC); keep it so the figures stay comparable.
  constexpr double kBenchInflation = 0.3;
  PolytopeOptions fast;
  fast.inflation_radius = kBenchInflation;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--dump" && i + 1 < argc) {
      dump = argv[++i];
    } else if (a == "--iterations" && i + 1 < argc) {  // default variant overrides (experiments)
      fast.max_iterations = std::atoi(argv[++i]);
    } else if (a == "--convergence" && i + 1 < argc) {
      fast.convergence_tolerance = std::atof(argv[++i]);
    } else if (a == "--thin") {
      fast.initial_ellipsoid = InitialEllipsoid::kThin;
    } else if (a == "--clearance") {
      fast.initial_ellipsoid = InitialEllipsoid::kClearance;
    } else if (a == "--mvie") {
      fast.metric = SeparationMetric::kMvie;
    } else if (a == "--powers" && i + 1 < argc) {  // comma-separated inertia powers
      fast.inertia_powers.clear();
      for (std::string list = argv[++i]; !list.empty();) {
        const size_t comma = list.find(',');
        fast.inertia_powers.push_back(std::atof(list.substr(0, comma).c_str()));
        list = comma == std::string::npos ? std::string() : list.substr(comma + 1);
      }
    } else if (a == "--seeds" && i + 1 < argc) {
      n_seeds = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: %s [--seeds N] [--dump DIR] [--iterations N] [--convergence X] [--thin|--clearance] [--mvie] "
                   "[--powers P,P,...]\n", argv[0]);
      return 2;
    }
  }
  if (const std::string err = fast.validate(); !err.empty()) {
    std::fprintf(stderr, "bad options: %s\n", err.c_str());
    return 2;
  }
  PolytopeOptions firi = PolytopeOptions::firi_reference(4);
  firi.inflation_radius = kBenchInflation;
  const size_t sizes[] = {64000, 128000, 268000};
  const char* tags[] = {"64k", "128k", "268k"};
  Figures all_fast, all_firi;
  std::vector<double> ratio;
  std::vector<std::pair<double, std::string>> losers;  // (volume ratio < 1, which input)
  int not_smaller = 0;
  std::string per_size;
  for (int k = 0; k < 3; ++k) {
    ForestOptions fo;
    fo.seed = 11 + static_cast<uint64_t>(k);
    fo.target_points = sizes[k];
    const Forest forest = make_forest(fo);
    const auto tg = Clock::now();
    const PointGrid grid(forest.points, 0.5);
    const double grid_ms = std::chrono::duration<double, std::milli>(Clock::now() - tg).count();
    const std::vector<Seed> seeds = make_seeds(grid, fo, fast.inflation_radius, n_seeds, 100 + static_cast<uint64_t>(k));
    if (!dump.empty()) write_dump(dump, tags[k], forest.points, seeds, fast);
    const Figures ff = run(fast, grid, seeds, true);
    const Figures fr = run(firi, grid, seeds, true);
    // Per-seed volume ratio (both succeeded on all seeds unless failures > 0).
    std::vector<double> rk;
    if (ff.failures == 0 && fr.failures == 0)
      for (size_t i = 0; i < ff.volume.size(); ++i) {
        rk.push_back(ff.volume[i] / fr.volume[i]);
        not_smaller += ff.volume[i] >= fr.volume[i] ? 1 : 0;
      }
    ratio.insert(ratio.end(), rk.begin(), rk.end());
    for (size_t i = 0; i < rk.size(); ++i)
      if (rk[i] < 1.0) losers.push_back({rk[i], std::string(tags[k]) + " seed " + std::to_string(i)});
    std::printf(
        "%s: %zu points, %d trees, grid %.1f ms, %zu seeds, %.0f points in box (mean)\n"
        "  default: median %.1f us, p95 %.1f us, volume %.2f m3, %.1f halfspaces, %.2f rounds, failures %d, "
        "violations %d, seed outside %d, cap exceeded %d\n"
        "  firi4:   median %.1f us, p95 %.1f us, volume %.2f m3, %.1f halfspaces, failures %d, violations %d, "
        "seed outside %d\n"
        "  volume default / firi4: mean %.3f, min %.3f\n"
        "  stage medians us (default | firi4): crop %.1f | %.1f, separation %.1f | %.1f, mvie %.1f | %.1f "
        "(%.1f | %.1f Newton steps per solve), reduce %.1f | %.1f\n",
        tags[k], forest.points.size(), forest.trees, grid_ms, seeds.size(), mean(ff.points), percentile(ff.us, 0.5),
        percentile(ff.us, 0.95), mean(ff.volume), mean(ff.halfspaces), mean(ff.iterations), ff.failures,
        ff.violations, ff.seed_outside, ff.cap_exceeded, percentile(fr.us, 0.5), percentile(fr.us, 0.95),
        mean(fr.volume), mean(fr.halfspaces), fr.failures, fr.violations, fr.seed_outside, mean(rk),
        rk.empty() ? 0.0 : *std::min_element(rk.begin(), rk.end()), percentile(ff.crop, 0.5), percentile(fr.crop, 0.5),
        percentile(ff.sep, 0.5), percentile(fr.sep, 0.5), percentile(ff.mvie, 0.5), percentile(fr.mvie, 0.5),
        mean(ff.newton), mean(fr.newton), percentile(ff.reduce, 0.5), percentile(fr.reduce, 0.5));
    const CorridorFigures cf = corridor_run(sizes[k], 31 + static_cast<uint64_t>(k));
    std::printf("  corridor: %s, %.1f m lane, %d polytopes, %.2f ms\n", cf.message.c_str(), cf.length, cf.polytopes,
                cf.ms);
    char buf[768];
    std::snprintf(buf, sizeof(buf),
                  "\"polytope_us_median_%s\": %.2f, \"polytope_us_p95_%s\": %.2f, \"volume_m3_mean_%s\": %.3f, "
                  "\"halfspaces_mean_%s\": %.2f, \"firi4_polytope_us_median_%s\": %.2f, "
                  "\"firi4_volume_m3_mean_%s\": %.3f, \"points_in_box_mean_%s\": %.0f, "
                  "\"corridor_ms_%s\": %.3f, \"corridor_polytopes_%s\": %d, ",
                  tags[k], percentile(ff.us, 0.5), tags[k], percentile(ff.us, 0.95), tags[k], mean(ff.volume),
                  tags[k], mean(ff.halfspaces), tags[k], percentile(fr.us, 0.5), tags[k], mean(fr.volume), tags[k],
                  mean(ff.points), tags[k], cf.ok ? cf.ms : -1.0, tags[k], cf.polytopes);
    per_size += buf;
    for (const auto& pair : {std::make_pair(&all_fast, &ff), std::make_pair(&all_firi, &fr)}) {
      Figures& dst = *pair.first;
      const Figures& src = *pair.second;
      dst.us.insert(dst.us.end(), src.us.begin(), src.us.end());
      dst.volume.insert(dst.volume.end(), src.volume.begin(), src.volume.end());
      dst.halfspaces.insert(dst.halfspaces.end(), src.halfspaces.begin(), src.halfspaces.end());
      dst.failures += src.failures;
      dst.violations += src.violations;
      dst.seed_outside += src.seed_outside;
      dst.cap_exceeded += src.cap_exceeded;
    }
  }
  std::sort(losers.begin(), losers.end());
  std::printf("inputs below firi4: %zu of %zu", losers.size(), ratio.size());
  for (size_t i = 0; i < std::min<size_t>(losers.size(), 8); ++i)
    std::printf("%s %s (%.4f)", i ? "," : ":", losers[i].second.c_str(), losers[i].first);
  std::printf("\n");
  const double frac_ge = ratio.empty() ? 0.0 : static_cast<double>(not_smaller) / static_cast<double>(ratio.size());
  std::printf(
      "{\"polytope_us_median\": %.2f, \"polytope_us_p95\": %.2f, \"volume_m3_mean\": %.3f, \"halfspaces_mean\": %.2f, "
      "\"firi4_polytope_us_median\": %.2f, \"firi4_polytope_us_p95\": %.2f, \"firi4_volume_m3_mean\": %.3f, "
      "\"firi4_halfspaces_mean\": %.2f, \"volume_ratio_mean\": %.4f, \"volume_ratio_min\": %.4f, "
      "\"volume_not_smaller_fraction\": %.3f, \"frac_ge_firi4\": %.4f, %s\"polytopes\": %zu, \"failures\": %d, \"violations\": %d, "
      "\"seed_outside\": %d, \"cap_exceeded\": %d}\n",
      percentile(all_fast.us, 0.5), percentile(all_fast.us, 0.95), mean(all_fast.volume), mean(all_fast.halfspaces),
      percentile(all_firi.us, 0.5), percentile(all_firi.us, 0.95), mean(all_firi.volume),
      mean(all_firi.halfspaces), mean(ratio), ratio.empty() ? 0.0 : *std::min_element(ratio.begin(), ratio.end()),
      frac_ge, frac_ge, per_size.c_str(),
      all_fast.us.size(), all_fast.failures + all_firi.failures, all_fast.violations + all_firi.violations,
      all_fast.seed_outside + all_firi.seed_outside, all_fast.cap_exceeded);
  return 0;
}
