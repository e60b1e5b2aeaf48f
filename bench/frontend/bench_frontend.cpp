// Front-end benchmark: KinodynamicAstar on seeded random forests, on real OccupancyViews
// (synthetic surface points -> MapBuilder insert -> serialize_window -> OccupancyView::parse,
// the `occupancy_map` path), each problem solved without a force and with a 2 m/s^2
// horizontal force in a random direction. Prints figures; the last stdout line is one
// JSON object. Never passes or fails on time.
//
// Searches run on InflatedViewChecker (built once per map, as the frontend does when a map
// arrives: checker_build_ms_* is its build time, NOT part of search_ms; FrontendComponent
// keeps one per map and reuses it for every search and map-hit check) and, for
// comparison, a subset on the per-query OccupancyViewChecker (direct_view_search_ms_*).
// Both give identical collision answers; the direct view has no GuideGrid (no detour term
// in the heuristic) and differs through that and the time budget.
// Timings are wall time with the default 50 ms budget: on a loaded machine more searches
// hit the budget, so success_rate depends on load too. search_cpu_ms_* is the thread CPU
// time of the same searches: it tracks the work done far better on a shared machine.
//
// Solvable: start and goal free at the inflation radius and 6-connected through free
// voxels (voxel centres free at the inflation radius): a geometric path exists. Goals lie
// within the 7.5 m horizon, so success means the path reaches the goal. success_rate is
// over solvable problems; success_rate_all over all.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <deque>
#include <random>
#include <string>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define GUST_CALLGRIND_START() CALLGRIND_START_INSTRUMENTATION
#define GUST_CALLGRIND_STOP() CALLGRIND_STOP_INSTRUMENTATION
#else
#define GUST_CALLGRIND_START()
#define GUST_CALLGRIND_STOP()
#endif

#include "forest_map.hpp"
#include "gust/frontend/kinodynamic_astar.hpp"
#include "gust/frontend/occupancy_checker.hpp"

using namespace gust::frontend;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kForests = 25;
constexpr int kProblemsPerForest = 8;  // 200 problems, each with and without the force
constexpr int kDirectEvery = 4;        // every 4th problem also on OccupancyViewChecker
constexpr double kForce = 2.0;         // m/s^2

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}
// CPU time of this thread (ms): on a loaded machine it excludes the time spent waiting
// for a core, so it tracks the work done far better than wall time.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}
double median(const std::vector<double>& v) { return percentile(v, 0.5); }
double max_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

// Free voxel centres of the window, 6-connected flood fill from `start`.
class FreeSpace {
 public:
  FreeSpace(const gust::mapping::OccupancyView& view, const CollisionChecker& checker, double r)
      : res_(view.resolution()), lo_(view.min_bound()) {
    const Eigen::Vector3d ext = view.max_bound() - lo_;
    for (int a = 0; a < 3; ++a) n_[a] = static_cast<int>(std::lround(ext[a] / res_));
    free_.assign(static_cast<size_t>(n_[0]) * n_[1] * n_[2], 0);
    for (int z = 0; z < n_[2]; ++z)
      for (int y = 0; y < n_[1]; ++y)
        for (int x = 0; x < n_[0]; ++x)
          free_[idx(x, y, z)] = checker.is_free(center(x, y, z), r) ? 1 : 0;
  }
  // True when the voxels of a and b are both free and connected.
  bool connected(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    int ka[3], kb[3];
    if (!key(a, ka) || !key(b, kb) || !free_[idx(ka[0], ka[1], ka[2])] ||
        !free_[idx(kb[0], kb[1], kb[2])])
      return false;
    std::vector<uint8_t> seen(free_.size(), 0);
    std::deque<size_t> q{idx(ka[0], ka[1], ka[2])};
    seen[q.front()] = 1;
    const size_t goal = idx(kb[0], kb[1], kb[2]);
    const size_t sy = static_cast<size_t>(n_[0]), sz = sy * static_cast<size_t>(n_[1]);
    while (!q.empty()) {
      const size_t c = q.front();
      q.pop_front();
      if (c == goal) return true;
      const int x = static_cast<int>(c % sy), y = static_cast<int>((c / sy) % n_[1]),
                z = static_cast<int>(c / sz);
      const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
      for (const auto& o : d) {
        const int X = x + o[0], Y = y + o[1], Z = z + o[2];
        if (X < 0 || Y < 0 || Z < 0 || X >= n_[0] || Y >= n_[1] || Z >= n_[2]) continue;
        const size_t i = idx(X, Y, Z);
        if (free_[i] && !seen[i]) {
          seen[i] = 1;
          q.push_back(i);
        }
      }
    }
    return false;
  }

 private:
  size_t idx(int x, int y, int z) const {
    return static_cast<size_t>(x) + static_cast<size_t>(n_[0]) * (static_cast<size_t>(y) + static_cast<size_t>(n_[1]) * static_cast<size_t>(z));
  }
  Eigen::Vector3d center(int x, int y, int z) const {
    return lo_ + res_ * (Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.5));
  }
  bool key(const Eigen::Vector3d& p, int k[3]) const {
    for (int a = 0; a < 3; ++a) {
      k[a] = static_cast<int>(std::floor((p[a] - lo_[a]) / res_));
      if (k[a] < 0 || k[a] >= n_[a]) return false;
    }
    return true;
  }
  double res_;
  Eigen::Vector3d lo_;
  int n_[3] = {0, 0, 0};
  std::vector<uint8_t> free_;
};

struct Figures {
  std::vector<double> search_ms, cpu_ms, expanded, checks;
  int problems = 0, solvable = 0, success = 0, success_all = 0, partial = 0;
  int failures_solvable = 0;
  void add(const SearchSummary& s, double cpu, bool solvable_problem) {
    ++problems;
    search_ms.push_back(static_cast<double>(s.search_time_us) * 1e-3);
    cpu_ms.push_back(cpu);
    expanded.push_back(s.expanded_nodes);
    checks.push_back(static_cast<double>(s.collision_checks));
    if (s.status == SearchStatus::kPartial) ++partial;
    if (s.reaches_goal) ++success_all;
    if (solvable_problem) {
      ++solvable;
      if (s.reaches_goal) ++success;
      else ++failures_solvable;
    }
  }
  double rate() const { return solvable ? static_cast<double>(success) / solvable : 0.0; }
};

}  // namespace

// Command line (profiling aids; the defaults are the benchmark):
//   --budget-ms X   time budget of each search (default: SearchOptions' 50 ms)
//   --forest F      search only forest F's problems (maps before it are still built: the
//                   problems are drawn from one RNG stream)
//   --problem K     with --forest: only problem K
//   --no-direct     skip the OccupancyViewChecker subset
//   --profile-build instrument the InflatedViewChecker builds instead of the searches
//   --slowest N     print the N searches with the most CPU time
//   --set KEY=VALUE override a numeric search option (position_resolution, heuristic_weight,
//                   shot_distance, collision_substeps, tau, time_weight,
//                   guide_after_expansions, guide_weight)
// Under `valgrind --tool=callgrind --instr-atstart=no` only the searches are instrumented.
struct Args {
  double budget_ms = 0.0;
  int forest = -1, problem = -1, slowest = 8;
  bool direct = true, profile_build = false;
  std::vector<std::string> sets;
};

bool set_option(SearchOptions* o, const std::string& kv) {
  const size_t eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string key = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  if (key == "position_resolution") o->position_resolution = v;
  else if (key == "heuristic_weight") o->heuristic_weight = v;
  else if (key == "shot_distance") o->shot_distance = v;
  else if (key == "collision_substeps") o->collision_substeps = static_cast<int>(v);
  else if (key == "tau") o->tau = v;
  else if (key == "time_weight") o->time_weight = v;
  else if (key == "guide_after_expansions") o->guide_after_expansions = static_cast<int>(v);
  else if (key == "guide_weight") o->guide_weight = v;
  else return false;
  return true;
}

int main(int argc, char** argv) {
  const auto t_start = Clock::now();
  Args args;
  for (int i = 1; i < argc; ++i) {
    const auto value = [&] {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--budget-ms")) args.budget_ms = std::atof(value());
    else if (!std::strcmp(argv[i], "--forest")) args.forest = std::atoi(value());
    else if (!std::strcmp(argv[i], "--problem")) args.problem = std::atoi(value());
    else if (!std::strcmp(argv[i], "--slowest")) args.slowest = std::atoi(value());
    else if (!std::strcmp(argv[i], "--no-direct")) args.direct = false;
    else if (!std::strcmp(argv[i], "--profile-build")) args.profile_build = true;
    else if (!std::strcmp(argv[i], "--set")) args.sets.push_back(value());
    else {
      std::fprintf(stderr, "unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  SearchOptions options;  // the defaults (= config/frontend.yaml)
  if (args.budget_ms > 0) options.time_budget_ms = args.budget_ms;
  for (const std::string& kv : args.sets)
    if (!set_option(&options, kv)) {
      std::fprintf(stderr, "bad --set %s\n", kv.c_str());
      return 2;
    }
  struct Timed {
    double cpu_ms, wall_ms;
    int forest, problem, force, expanded;
    std::string status;
  };
  std::vector<Timed> timed;
  KinodynamicAstar astar(options);
  const Eigen::Vector3d center(0, 0, 1.5), half(6, 6, 3);  // config/mapping.yaml's window
  Figures all, no_force, with_force, direct;
  std::vector<double> map_ms, prep_ms, build_cpu_ms, boundary_share;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> uxy(-5.3, 5.3), uz(0.8, 2.5), uang(-M_PI, M_PI);
  int problem_index = 0;
  std::vector<std::string> failure_lines;

  for (int f = 0; f < kForests && (args.forest < 0 || f <= args.forest); ++f) {
    test_worlds::ForestSpec spec;
    spec.region_min = {-6.0, -6.0};
    spec.region_max = {6.0, 6.0};
    spec.count = 60;  // ~0.4 trees / m^2 before the gap rule trims it
    spec.min_gap = 0.7;
    const auto trees = test_worlds::random_forest(spec, 1000 + static_cast<uint64_t>(f));
    std::string error;
    const auto t0 = Clock::now();
    const auto view = test_worlds::forest_view(trees, center, half, 0.1, true, &error);
    const auto t1 = Clock::now();
    if (!view) {
      std::fprintf(stderr, "forest %d: %s\n", f, error.c_str());
      return 1;
    }
    if (args.profile_build) GUST_CALLGRIND_START();
    const double b0 = thread_cpu_ms();
    const InflatedViewChecker fast(*view, options.inflation_radius);
    build_cpu_ms.push_back(thread_cpu_ms() - b0);
    if (args.profile_build) GUST_CALLGRIND_STOP();
    const auto t2 = Clock::now();
    map_ms.push_back(ms(t0, t1));
    prep_ms.push_back(ms(t1, t2));
    boundary_share.push_back(static_cast<double>(fast.boundary_voxels()) /
                             static_cast<double>(fast.voxels()));
    const OccupancyViewChecker exact(*view);
    const FreeSpace space(*view, fast, options.inflation_radius);

    for (int k = 0; k < kProblemsPerForest; ++k, ++problem_index) {
      SearchProblem p;
      // Free start and goal, 4 to 7.3 m apart (inside the horizon).
      for (int tries = 0; tries < 1000; ++tries) {
        p.start_p = {uxy(rng), uxy(rng), uz(rng)};
        p.goal_p = {uxy(rng), uxy(rng), uz(rng)};
        const double d = (p.goal_p - p.start_p).norm();
        if (d >= 4.0 && d <= 7.3 && fast.is_free(p.start_p, options.inflation_radius) &&
            fast.is_free(p.goal_p, options.inflation_radius))
          break;
      }
      const bool solvable = space.connected(p.start_p, p.goal_p);
      const double ang = uang(rng);
      if ((args.forest >= 0 && f != args.forest) || (args.problem >= 0 && k != args.problem)) continue;
      for (const bool force_on : {false, true}) {
        p.nominal_force = force_on ? Eigen::Vector3d(kForce * std::cos(ang), kForce * std::sin(ang), 0)
                                   : Eigen::Vector3d::Zero();
        p.start_a = p.nominal_force;  // hovering against it
        SearchResult path;
        if (!args.profile_build) GUST_CALLGRIND_START();
        const double c0 = thread_cpu_ms();
        const SearchSummary s = astar.search(p, fast, &path);
        const double cpu = thread_cpu_ms() - c0;
        if (!args.profile_build) GUST_CALLGRIND_STOP();
        all.add(s, cpu, solvable);
        (force_on ? with_force : no_force).add(s, cpu, solvable);
        timed.push_back({cpu, static_cast<double>(s.search_time_us) * 1e-3, f, k, force_on ? 1 : 0,
                         s.expanded_nodes, to_string(s.status)});
        if (solvable && !s.reaches_goal && failure_lines.size() < 12) {
          char line[256];
          std::snprintf(line, sizeof line, "  forest %d problem %d force %d: %s", f, k, force_on ? 1 : 0,
                        s.brief().c_str());
          failure_lines.push_back(line);
        }
        if (args.direct && problem_index % kDirectEvery == 0) {
          SearchResult path2;
          const double d0 = thread_cpu_ms();
          const SearchSummary sd = astar.search(p, exact, &path2);
          direct.add(sd, thread_cpu_ms() - d0, solvable);
        }
      }
    }
  }

  auto line = [](const char* name, const Figures& f) {
    std::printf("%-22s %3d searches, %3d solvable: success %.3f of solvable (%d/%d), %.3f of all; "
                "search ms median %.3f p95 %.3f max %.3f (thread CPU ms median %.3f p95 %.3f max "
                "%.3f); expanded median %.0f p95 %.0f; collision checks median %.0f\n",
                name, f.problems, f.solvable, f.rate(), f.success, f.solvable,
                f.problems ? static_cast<double>(f.success_all) / f.problems : 0.0, median(f.search_ms),
                percentile(f.search_ms, 0.95), max_of(f.search_ms), median(f.cpu_ms),
                percentile(f.cpu_ms, 0.95), max_of(f.cpu_ms), median(f.expanded),
                percentile(f.expanded, 0.95), median(f.checks));
  };
  std::printf("maps: %d forests, window %.0fx%.0fx%.0f m at 0.1 m; MapBuilder + serialize + parse median "
              "%.1f ms; InflatedViewChecker build median %.2f ms max %.2f ms, thread CPU median %.2f ms "
              "(boundary label cells %.1f %%)\n",
              static_cast<int>(map_ms.size()), 2 * half.x(), 2 * half.y(), 2 * half.z(), median(map_ms),
              median(prep_ms), max_of(prep_ms), median(build_cpu_ms), 100.0 * median(boundary_share));
  line("all", all);
  line("no force", no_force);
  line("2 m/s^2 force", with_force);
  if (args.direct) line("direct view (subset)", direct);
  for (const auto& l : failure_lines) std::printf("%s\n", l.c_str());
  std::sort(timed.begin(), timed.end(), [](const Timed& a, const Timed& b) { return a.cpu_ms > b.cpu_ms; });
  for (size_t i = 0; i < timed.size() && static_cast<int>(i) < args.slowest; ++i)
    std::printf("  slow: forest %d problem %d force %d: cpu %.2f ms wall %.2f ms expanded %d %s\n",
                timed[i].forest, timed[i].problem, timed[i].force, timed[i].cpu_ms, timed[i].wall_ms,
                timed[i].expanded, timed[i].status.c_str());
  std::fprintf(stderr, "  total %.1f s\n", ms(t_start, Clock::now()) * 1e-3);
  std::printf(
      "{\"search_ms_median\": %.4f, \"search_ms_p95\": %.4f, \"search_ms_max\": %.4f, "
      "\"expanded_nodes_median\": %.1f, \"success_rate\": %.4f, \"success_rate_all\": %.4f, "
      "\"problems\": %d, \"searches\": %d, \"solvable_searches\": %d, "
      "\"search_cpu_ms_median\": %.4f, \"search_cpu_ms_p95\": %.4f, \"search_cpu_ms_max\": %.4f, "
      "\"expanded_nodes_p95\": %.1f, \"collision_checks_median\": %.1f, "
      "\"search_ms_median_no_force\": %.4f, \"search_ms_median_force\": %.4f, "
      "\"search_ms_p95_force\": %.4f, \"success_rate_no_force\": %.4f, \"success_rate_force\": %.4f, "
      "\"direct_view_search_ms_median\": %.4f, \"direct_view_search_ms_p95\": %.4f, "
      "\"checker_build_ms_median\": %.3f, \"checker_build_ms_max\": %.3f, "
      "\"checker_build_cpu_ms_median\": %.3f, "
      "\"map_build_ms_median\": %.3f, \"time_budget_ms\": %.1f, \"force_m_s2\": %.1f}\n",
      median(all.search_ms), percentile(all.search_ms, 0.95), max_of(all.search_ms), median(all.expanded),
      all.rate(), all.problems ? static_cast<double>(all.success_all) / all.problems : 0.0,
      all.problems / 2, all.problems, all.solvable, median(all.cpu_ms), percentile(all.cpu_ms, 0.95),
      max_of(all.cpu_ms), percentile(all.expanded, 0.95), median(all.checks),
      median(no_force.search_ms), median(with_force.search_ms), percentile(with_force.search_ms, 0.95),
      no_force.rate(), with_force.rate(), median(direct.search_ms), percentile(direct.search_ms, 0.95),
      median(prep_ms), max_of(prep_ms), median(build_cpu_ms), median(map_ms), options.time_budget_ms, kForce);
  return 0;
}
