#include "gust/frontend/kinodynamic_astar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "gust/frontend/clearance.hpp"
#include "gust/frontend/double_integrator.hpp"

namespace gust::frontend {

namespace {

constexpr int32_t kPosKeyCenter = 1 << 15;  // 16 bits per position axis
constexpr int32_t kVelKeyCenter = 16;       // 5 bits per velocity axis
constexpr double kLimitTol = 1e-9;
constexpr double kDeadCost = std::numeric_limits<double>::infinity();  // g of a rejected node

uint64_t mix(uint64_t x) {  // splitmix64 finaliser
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}



struct HeapLess {  // std heap is a max-heap: invert for the lowest f on top
  template <class E>
  bool operator()(const E& a, const E& b) const {
    return a.f > b.f;
  }
};

std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(3);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

std::string num_str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

const char* to_string(SearchStatus s) {
  switch (s) {
    case SearchStatus::kSuccess: return "kSuccess";
    case SearchStatus::kPartial: return "kPartial";
    case SearchStatus::kInvalidInput: return "kInvalidInput";
    case SearchStatus::kStartInCollision: return "kStartInCollision";
    case SearchStatus::kGoalInCollision: return "kGoalInCollision";
    case SearchStatus::kNoPath: return "kNoPath";
    case SearchStatus::kTimeBudgetExceeded: return "kTimeBudgetExceeded";
    case SearchStatus::kMaxExpansions: return "kMaxExpansions";
  }
  return "unknown";
}

std::string SearchSummary::brief() const {
  std::ostringstream s;
  s.precision(4);
  s << to_string(status) << ": " << message << " (expanded " << expanded_nodes << ", "
    << search_time_us << " us, " << path_duration << " s, cost " << cost << ")";
  return s.str();
}

KinodynamicAstar::KinodynamicAstar(const SearchOptions& options) : options_(options) {
  if (const std::string bad = options_.validate(); !bad.empty())
    throw std::invalid_argument("SearchOptions: " + bad);
  primitives_.reserve(options_.input_levels.size() * options_.input_levels.size() *
                      options_.input_levels.size());
  if (options_.goal_search_radius > 0) {
    const double step = options_.position_resolution;
    const int n = static_cast<int>(std::floor(options_.goal_search_radius / step + 1e-9));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
        for (int k = -n; k <= n; ++k) {
          const Eigen::Vector3d o = step * Eigen::Vector3d(i, j, k);
          if ((i || j || k) && o.norm() <= options_.goal_search_radius + 1e-9)
            goal_offsets_.push_back(o);
        }
    std::stable_sort(goal_offsets_.begin(), goal_offsets_.end(),
                     [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                       return a.squaredNorm() < b.squaredNorm();
                     });
  }
  inv_pos_res_ = 1.0 / options_.position_resolution;
  inv_vel_res_ = options_.velocity_resolution > 0 ? 1.0 / options_.velocity_resolution : 0.0;
  nodes_.reserve(1 << 14);
  heap_.reserve(1 << 15);
  table_keys_.assign(1 << 16, 0);
  table_nodes_.assign(1 << 16, -1);
  table_gen_.assign(1 << 16, 0);
  init_primitives_.reserve(static_cast<size_t>(options_.init_durations));
  unsure_.reserve(1024);
}

std::array<std::vector<double>, 3> KinodynamicAstar::input_levels_for(
    const Eigen::Vector3d& nominal_force) const {
  std::array<std::vector<double>, 3> levels;
  for (int a = 0; a < 3; ++a) {
    std::vector<double>& l = levels[static_cast<size_t>(a)];
    l = options_.input_levels;
    const double balance = -nominal_force[a];
    if (!options_.force_balance_level || l.size() < 3 || !std::isfinite(balance) ||
        std::abs(balance) > options_.max_acc)
      continue;
    const auto [lo, hi] = std::minmax_element(l.begin(), l.end());
    size_t best = l.size();
    for (size_t i = 0; i < l.size(); ++i) {
      if (std::abs(l[i] - balance) < 1e-9) {  // already a level
        best = l.size();
        break;
      }
      if (&l[i] == &*lo || &l[i] == &*hi) continue;
      if (best == l.size() || std::abs(l[i] - balance) < std::abs(l[best] - balance)) best = i;
    }
    if (best < l.size()) l[best] = balance;
  }
  return levels;
}

void KinodynamicAstar::build_primitives(const Eigen::Vector3d& nominal_force) {
  const auto levels = input_levels_for(nominal_force);
  primitives_.clear();
  for (double x : levels[0])
    for (double y : levels[1])
      for (double z : levels[2]) {
        const Eigen::Vector3d r(x, y, z);
        primitives_.push_back({r, options_.tau, r.squaredNorm() * options_.tau});
      }
}

double KinodynamicAstar::effective_horizon(const Eigen::Vector3d& start,
                                           const Eigen::Vector3d& goal,
                                           const CollisionChecker& checker) const {
  double reach = options_.horizon;
  Eigen::Vector3d lo, hi;
  const Eigen::Vector3d d = goal - start;
  const double len = d.norm();
  if (!(len > 0) || !checker.known_region(&lo, &hi)) return reach;
  const double margin = options_.inflation_radius + options_.position_resolution;
  lo.array() += margin;
  hi.array() -= margin;
  // Exit distance of the ray start + t d / len from the shrunk box (slab method).
  double t_exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double u = d[a] / len;
    if (u > 1e-12) t_exit = std::min(t_exit, (hi[a] - start[a]) / u);
    if (u < -1e-12) t_exit = std::min(t_exit, (lo[a] - start[a]) / u);
  }
  reach = std::min(reach, t_exit);
  return std::max(reach, std::min(options_.horizon, 1.0));
}

bool KinodynamicAstar::key_of(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                              uint64_t* key) const {
  uint64_t k = 0;
  for (int a = 0; a < 3; ++a) {
    const double t = (p[a] - origin_[a]) * inv_pos_res_;
    if (!(t > -kPosKeyCenter && t < kPosKeyCenter - 1)) return false;  // NaN too
    int32_t q = static_cast<int32_t>(t);  // floor without the libm call
    q -= static_cast<double>(q) > t;
    if (q <= -kPosKeyCenter) return false;
    k |= static_cast<uint64_t>(q + kPosKeyCenter) << (16 * a);
  }
  if (inv_vel_res_ > 0) {
    for (int a = 0; a < 3; ++a) {
      // Starts beyond max_vel may fall outside the bins: clamp (coarser, still valid).
      const int32_t q = std::clamp(static_cast<int32_t>(std::floor(v[a] * inv_vel_res_)) +
                                       kVelKeyCenter, 0, 31);
      k |= static_cast<uint64_t>(q) << (48 + 5 * a);
    }
  }
  *key = k;
  return true;
}

int32_t KinodynamicAstar::find(uint64_t key) const {
  const size_t mask = table_keys_.size() - 1;
  for (size_t i = mix(key) & mask;; i = (i + 1) & mask) {
    if (table_gen_[i] != generation_) return -1;
    if (table_keys_[i] == key) return table_nodes_[i];
  }
}

void KinodynamicAstar::insert(uint64_t key, int32_t node) {
  if (2 * (table_size_ + 1) > table_keys_.size()) grow_table();
  const size_t mask = table_keys_.size() - 1;
  size_t i = mix(key) & mask;
  while (table_gen_[i] == generation_) i = (i + 1) & mask;
  table_gen_[i] = generation_;
  table_keys_[i] = key;
  table_nodes_[i] = node;
  ++table_size_;
}

void KinodynamicAstar::grow_table() {
  const size_t cap = 2 * table_keys_.size();
  table_keys_.assign(cap, 0);
  table_nodes_.assign(cap, -1);
  table_gen_.assign(cap, 0);
  generation_ = 1;
  table_size_ = 0;
  for (size_t n = 0; n < nodes_.size(); ++n) insert(nodes_[n].key, static_cast<int32_t>(n));
}

void KinodynamicAstar::reset_scratch() {
  nodes_.clear();
  heap_.clear();
  table_size_ = 0;
  if (++generation_ == 0) {  // wrapped: stale stamps could alias, clear once
    std::fill(table_gen_.begin(), table_gen_.end(), 0u);
    generation_ = 1;
  }
}

double KinodynamicAstar::heuristic(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                   double* time) const {
  const Connection c = optimal_connection(p, v, goal_p_, goal_v_, force_, options_.time_weight);
  *time = c.duration;
  return guide_ ? c.cost + guide_penalty(p) : c.cost;
}

namespace {
constexpr double kGuideCutOff = 1e6;  // added to h beyond the guide's reach: tried last
bool guide_cell(const GuideGrid& g, const Eigen::Vector3d& p, std::array<int, 3>* c) {
  for (int a = 0; a < 3; ++a) {
    const double t = (p[a] - g.min[a]) * (1.0 / g.cell);
    if (!(t >= 0) || !(t < g.dims[static_cast<size_t>(a)])) return false;
    (*c)[static_cast<size_t>(a)] = static_cast<int>(t);
  }
  return true;
}
}  // namespace

double KinodynamicAstar::guide_penalty(const Eigen::Vector3d& p) const {
  std::array<int, 3> c;
  if (!guide_ || !guide_cell(*guide_, p, &c)) return 0.0;
  const auto& d = guide_->dims;
  const uint16_t steps = guide_steps_[static_cast<size_t>(c[0] + d[0] * (c[1] + d[1] * c[2]))];
  if (steps == kGuideUnreached) return kGuideCutOff;
  const int straight = std::abs(c[0] - guide_goal_[0]) + std::abs(c[1] - guide_goal_[1]) +
                       std::abs(c[2] - guide_goal_[2]);
  return guide_scale_ * guide_->cell * std::max(0, steps - straight);
}

bool KinodynamicAstar::activate_guide(const CollisionChecker& checker) {
  const GuideGrid* g = checker.guide_grid();
  if (!g || g->radius != options_.inflation_radius || g->passable.empty()) return false;
  const auto& d = g->dims;
  if (!guide_cell(*g, goal_p_, &guide_goal_)) return false;
  const size_t n = g->passable.size();
  const auto index = [&](int x, int y, int z) { return static_cast<size_t>(x + d[0] * (y + d[1] * z)); };
  const size_t goal = index(guide_goal_[0], guide_goal_[1], guide_goal_[2]);
  // The seed need not be passable itself (a goal near a surface), but must be inside the
  // outermost layer for the unchecked neighbours.
  for (size_t a = 0; a < 3; ++a)
    if (guide_goal_[a] < 1 || guide_goal_[a] > d[a] - 2) return false;
  guide_steps_.assign(n, kGuideUnreached);
  guide_queue_.clear();
  guide_queue_.push_back(static_cast<int32_t>(goal));
  guide_steps_[goal] = 0;
  // Breadth first until a little beyond the start's distance: the search lives there.
  // The grid's outermost layer is never passable, so neighbours need no bounds checks.
  std::array<int, 3> start_cell;
  const size_t start = guide_cell(*g, origin_, &start_cell)
                           ? index(start_cell[0], start_cell[1], start_cell[2])
                           : n;
  const int64_t offsets[6] = {1, -1, d[0], -d[0], int64_t{d[0]} * d[1], -int64_t{d[0]} * d[1]};
  const uint8_t* passable = g->passable.data();
  uint16_t* steps = guide_steps_.data();
  int limit = kGuideUnreached - 1;
  for (size_t head = 0; head < guide_queue_.size(); ++head) {
    const int64_t i = guide_queue_[head];
    const int s = steps[i];
    if (s >= limit) break;
    if (static_cast<size_t>(i) == start) limit = std::min(limit, s + s / 4 + 8);
    for (const int64_t o : offsets) {
      const int64_t j = i + o;
      if (!passable[j] || steps[j] != kGuideUnreached) continue;
      steps[j] = static_cast<uint16_t>(s + 1);
      guide_queue_.push_back(static_cast<int32_t>(j));
    }
  }
  guide_ = g;
  guide_scale_ = options_.guide_weight * options_.time_weight / options_.max_vel;
  // Re-key the open list: h_old = (f - g) / lambda.
  const double lambda = options_.heuristic_weight;
  heap_.clear();
  for (size_t i = 0; i < nodes_.size(); ++i) {
    Node& node = nodes_[i];
    if (node.closed || !(node.g < kDeadCost)) continue;
    node.f += lambda * guide_penalty(node.p);
    heap_.push_back({node.f, static_cast<int32_t>(i)});
  }
  std::make_heap(heap_.begin(), heap_.end(), HeapLess{});
  return true;
}

bool KinodynamicAstar::primitive_free(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                      const Eigen::Vector3d& a, double duration,
                                      const CollisionChecker& checker) {
  int n = std::max(
      1, static_cast<int>(std::ceil(options_.collision_substeps * duration / options_.tau - 1e-9)));
  // A start faster than max_vel: keep the step between checks within search_step_bound()
  // (clearance.hpp); |v(t)| is convex in t, so its ends bound it.
  const double speed = std::max(v.norm(), (v + duration * a).norm());
  n = std::max(n, static_cast<int>(std::ceil(speed * duration / search_step_bound(options_) - 1e-9)));
  // The end first (a primitive into an obstacle usually fails there), then the middle,
  // then the rest by stride: a blocked primitive is found after few checks.
  unsure_.clear();
  if (!point_quick(p + duration * v + (0.5 * duration * duration) * a, checker)) return false;
  const auto at = [&](int k) {
    const double t = duration * static_cast<double>(k) / n;
    return p + t * v + (0.5 * t * t) * a;
  };
  const int mid = n / 2;
  if (mid > 0 && !point_quick(at(mid), checker)) return false;
  for (int stride : {4, 1})
    for (int k = 1; k < n; ++k) {
      if (k == mid || (stride == 4 ? k % 4 != 0 : k % 4 == 0)) continue;
      if (!point_quick(at(k), checker)) return false;
    }
  return unsure_free(checker);
}

bool KinodynamicAstar::try_shot(const Node& node, const CollisionChecker& checker) {
  const double max_acc = options_.max_acc + kLimitTol;
  const double max_vel = options_.max_vel + kLimitTol;
  // A longer shot needs less acceleration; try two stretches when the optimum is too hard.
  for (const double stretch : {1.0, 1.5, 2.0}) {
    const double t_end = std::max(node.h_time * stretch, kMinConnectionTime);
    const Eigen::Matrix<double, 3, 4> c = connection_cubic(node.p, node.v, goal_p_, goal_v_, t_end);
    bool ok = true;
    for (int a = 0; a < 3 && ok; ++a) {
      // Input r = p'' - b is linear in time: its extremes are at the ends.
      const double r0 = 2.0 * c(a, 2) - force_[a];
      const double r1 = 2.0 * c(a, 2) + 6.0 * c(a, 3) * t_end - force_[a];
      if (std::abs(r0) > max_acc || std::abs(r1) > max_acc) ok = false;
      // Velocity is quadratic: ends and the interior stationary point.
      const double v1 = c(a, 1) + t_end * (2.0 * c(a, 2) + 3.0 * t_end * c(a, 3));
      if (std::abs(c(a, 1)) > max_vel || std::abs(v1) > max_vel) ok = false;
      if (std::abs(c(a, 3)) > 1e-12) {
        const double s = -c(a, 2) / (3.0 * c(a, 3));
        if (s > 0 && s < t_end && std::abs(c(a, 1) - c(a, 2) * c(a, 2) / (3.0 * c(a, 3))) > max_vel)
          ok = false;
      }
    }
    if (!ok) continue;
    const double dt = options_.tau / options_.collision_substeps;
    const int n = std::max(1, static_cast<int>(std::ceil(t_end / dt)));
    unsure_.clear();
    for (int k = 1; k <= n; ++k) {
      const double s = t_end * static_cast<double>(k) / n;
      const Eigen::Vector3d p = c.col(0) + s * (c.col(1) + s * (c.col(2) + s * c.col(3)));
      if (!point_quick(p, checker)) return false;
    }
    if (!unsure_free(checker)) return false;
    shot_coeffs_ = c;
    shot_duration_ = t_end;
    shot_cost_ = connection_cost(node.p, node.v, goal_p_, goal_v_, force_, options_.time_weight,
                                 t_end);
    return true;
  }
  return false;
}

int KinodynamicAstar::expand(int32_t index, const std::vector<Primitive>& prims,
                             const CollisionChecker& checker) {
  // Copy: nodes_ may reallocate while children are appended.
  const Eigen::Vector3d p = nodes_[static_cast<size_t>(index)].p;
  const Eigen::Vector3d v = nodes_[static_cast<size_t>(index)].v;
  const double g = nodes_[static_cast<size_t>(index)].g;
  const uint64_t parent_key = nodes_[static_cast<size_t>(index)].key;
  const double max_vel = options_.max_vel + kLimitTol;
  const double lambda = options_.heuristic_weight;
  int count = 0;
  for (const Primitive& prim : prims) {
    const double d = prim.duration;
    const Eigen::Vector3d a = prim.input + force_;
    const Eigen::Vector3d v1 = v + d * a;
    if (v1.cwiseAbs().maxCoeff() > max_vel) continue;  // v is linear in t: the end suffices
    const Eigen::Vector3d p1 = p + d * v + (0.5 * d * d) * a;
    uint64_t key;
    if (!key_of(p1, v1, &key) || key == parent_key) continue;
    const double g1 = g + prim.effort + options_.time_weight * d;
    const int32_t existing = find(key);
    if (existing >= 0) {
      const Node& n = nodes_[static_cast<size_t>(existing)];
      if (n.closed || g1 >= n.g) continue;
    }
    // The end only: the sub-steps are checked if and when the child is popped.
    ++collision_checks_;
    if (!checker.is_free(p1, options_.inflation_radius)) continue;
    double h_time;
    const double h = heuristic(p1, v1, &h_time);
    const Node child{p1, v1, prim.input, d, g1, g1 + lambda * h, h_time, key, index, false, false};
    int32_t at = existing;
    if (existing >= 0) {
      nodes_[static_cast<size_t>(existing)] = child;
    } else {
      at = static_cast<int32_t>(nodes_.size());
      nodes_.push_back(child);
      insert(key, at);
    }
    heap_.push_back({child.f, at});
    std::push_heap(heap_.begin(), heap_.end(), HeapLess{});
    ++count;
  }
  return count;
}

void KinodynamicAstar::build_path(int32_t terminal, bool with_shot, SearchResult* out) const {
  std::vector<int32_t> chain;
  for (int32_t i = terminal; i >= 0; i = nodes_[static_cast<size_t>(i)].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  out->segments.reserve(chain.size() + 1);
  double t = 0.0;
  for (size_t k = 1; k < chain.size(); ++k) {
    const Node& parent = nodes_[static_cast<size_t>(chain[k - 1])];
    const Node& node = nodes_[static_cast<size_t>(chain[k])];
    PathSegment s;
    s.t_start = t;
    s.duration = node.duration;
    s.coeffs.col(0) = parent.p;
    s.coeffs.col(1) = parent.v;
    s.coeffs.col(2) = 0.5 * (node.input + force_);
    s.coeffs.col(3).setZero();
    out->segments.push_back(s);
    t += node.duration;
  }
  if (with_shot) {
    PathSegment s;
    s.t_start = t;
    s.duration = shot_duration_;
    s.coeffs = shot_coeffs_;
    s.shot = true;
    out->segments.push_back(s);
  }
}

SearchSummary KinodynamicAstar::search(const SearchProblem& problem,
                                       const CollisionChecker& checker, SearchResult* out) {
  const auto t0 = std::chrono::steady_clock::now();
  SearchSummary sum;
  sum.nominal_force = problem.nominal_force;
  sum.goal_used = problem.goal_p;
  sum.max_expansions = options_.max_expansions;
  sum.time_budget_ms = options_.time_budget_ms;
  collision_checks_ = 0;
  out->clear();
  out->start_time = problem.start_time;
  out->nominal_force = problem.nominal_force;
  out->start_yaw = problem.start_yaw;
  out->yaw_min_speed = options_.yaw_min_speed;
  auto finish = [&](SearchStatus status, std::string message) {
    sum.status = status;
    sum.message = std::move(message);
    sum.usable = status == SearchStatus::kSuccess || status == SearchStatus::kPartial;
    sum.reaches_goal = status == SearchStatus::kSuccess;
    sum.partial = status == SearchStatus::kPartial;
    if (!sum.usable) out->segments.clear();
    out->reaches_goal = sum.reaches_goal;
    out->partial = sum.partial;
    out->goal = sum.goal_used;
    sum.path_duration = out->duration();
    sum.collision_checks = collision_checks_;
    sum.search_time_us = std::chrono::duration_cast<std::chrono::microseconds>(
                             std::chrono::steady_clock::now() - t0)
                             .count();
    return sum;
  };

  if (!problem.start_p.allFinite() || !problem.start_v.allFinite() ||
      !problem.start_a.allFinite() || !problem.goal_p.allFinite() || !problem.goal_v.allFinite() ||
      !problem.nominal_force.allFinite() || !std::isfinite(problem.start_yaw))
    return finish(SearchStatus::kInvalidInput, "non-finite start, goal or force");
  if (problem.goal_v.cwiseAbs().maxCoeff() > options_.max_vel + kLimitTol)
    return finish(SearchStatus::kInvalidInput,
                  "goal velocity " + vec_str(problem.goal_v) + " beyond max_vel per axis");
  const double radius = options_.inflation_radius;
  if (!checker.is_free(problem.start_p, radius))
    return finish(SearchStatus::kStartInCollision,
                  "start " + vec_str(problem.start_p) + " within inflation radius of an obstacle");

  sum.horizon_used = effective_horizon(problem.start_p, problem.goal_p, checker);
  const bool far = (problem.goal_p - problem.start_p).norm() > sum.horizon_used;
  sum.far_goal = far;
  const double start_goal_distance = (problem.goal_p - problem.start_p).norm();
  Eigen::Vector3d goal = problem.goal_p;
  // A far goal is never reached by this search, so its occupancy does not matter (and a
  // map window usually does not even contain it).
  if (!far && !checker.is_free(goal, radius)) {
    bool found = false;
    // Only on the vehicle's side of the obstacle (the half-space facing the start): the
    // nearest free point on the far side is behind the obstacle, not where the user meant.
    const Eigen::Vector3d toward = problem.start_p - problem.goal_p;
    for (const Eigen::Vector3d& o : goal_offsets_)
      if (o.dot(toward) > 0.0 && checker.is_free(problem.goal_p + o, radius)) {
        goal = problem.goal_p + o;
        found = true;
        break;
      }
    if (!found)
      return finish(SearchStatus::kGoalInCollision,
                    "goal " + vec_str(problem.goal_p) + " occupied and no free point on the vehicle's side within " +
                        num_str(options_.goal_search_radius) + " m");
    sum.goal_substituted = true;
    sum.goal_used = goal;
  }

  origin_ = problem.start_p;
  guide_ = nullptr;
  goal_p_ = goal;
  goal_v_ = problem.goal_v;
  force_ = problem.nominal_force;
  build_primitives(force_);
  reset_scratch();

  // The start's current input, clipped to what the vehicle can produce.
  const Eigen::Vector3d r0 = (problem.start_a - force_).cwiseMax(-options_.max_acc)
                                 .cwiseMin(options_.max_acc);
  init_primitives_.clear();
  for (int k = 1; k <= options_.init_durations; ++k) {
    const double d = options_.tau * k / options_.init_durations;
    init_primitives_.push_back({r0, d, r0.squaredNorm() * d});
  }

  Node root{};
  root.p = problem.start_p;
  root.v = problem.start_v;
  root.input = r0;
  root.duration = 0.0;
  root.g = 0.0;
  root.f = options_.heuristic_weight * heuristic(root.p, root.v, &root.h_time);
  root.parent = -1;
  root.closed = false;
  root.verified = true;
  key_of(root.p, root.v, &root.key);  // the origin's voxel: always in range
  nodes_.push_back(root);
  insert(root.key, 0);
  heap_.push_back({root.f, 0});

  const double budget_us = options_.time_budget_ms * 1000.0;
  bool first = true;
  int32_t terminal = -1;
  bool with_shot = false;
  SearchStatus status = SearchStatus::kNoPath;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), HeapLess{});
    const HeapEntry top = heap_.back();
    heap_.pop_back();
    Node& node = nodes_[static_cast<size_t>(top.node)];
    // Stale entry of an improved node, or a node found in collision.
    if (node.closed || top.f != node.f || !(node.g < kDeadCost)) continue;
    if (!node.verified) {
      const Node& parent = nodes_[static_cast<size_t>(node.parent)];
      if (!primitive_free(parent.p, parent.v, node.input + force_, node.duration, checker)) {
        node.g = node.f = kDeadCost;  // any later child may claim the cell
        ++sum.rejected_nodes;
        continue;
      }
      node.verified = true;
    }
    node.closed = true;
    ++sum.expanded_nodes;
    if (sum.expanded_nodes == options_.guide_after_expansions && !far)
      sum.guided = activate_guide(checker);
    if ((node.p - goal_p_).norm() <= options_.shot_distance && try_shot(node, checker)) {
      terminal = top.node;
      with_shot = true;
      status = SearchStatus::kSuccess;
      break;
    }
    if (far && top.node != 0 && (node.p - origin_).norm() >= sum.horizon_used &&
        (node.p - goal_p_).norm() < start_goal_distance) {
      terminal = top.node;
      status = SearchStatus::kPartial;
      break;
    }
    if (sum.expanded_nodes >= options_.max_expansions) {
      status = SearchStatus::kMaxExpansions;
      break;
    }
    if ((sum.expanded_nodes & 15) == 0 &&
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() >
            budget_us) {
      status = SearchStatus::kTimeBudgetExceeded;
      break;
    }
    // The root continues its current input first (acceleration continuity), and may
    // switch to any regular primitive: continuing alone can drift a vehicle under a
    // strong force into a state it cannot escape.
    if (first) sum.generated_nodes += expand(top.node, init_primitives_, checker);
    sum.generated_nodes += expand(top.node, primitives_, checker);
    first = false;
  }

  switch (status) {
    case SearchStatus::kSuccess: {
      build_path(terminal, with_shot, out);
      sum.cost = nodes_[static_cast<size_t>(terminal)].g + shot_cost_;
      std::string msg = "reached the goal";
      if (sum.goal_substituted)
        msg += " (substitute " + vec_str(goal) + " for occupied " + vec_str(problem.goal_p) + ")";
      return finish(status, msg);
    }
    case SearchStatus::kPartial:
      build_path(terminal, false, out);
      sum.cost = nodes_[static_cast<size_t>(terminal)].g;
      return finish(status, "goal beyond the " + num_str(sum.horizon_used) +
                                " m horizon: partial path to " +
                                vec_str(nodes_[static_cast<size_t>(terminal)].p));
    case SearchStatus::kMaxExpansions:
      return finish(status, "no path within " + std::to_string(options_.max_expansions) +
                                " expansions");
    case SearchStatus::kTimeBudgetExceeded:
      return finish(status, "no path within the " + num_str(options_.time_budget_ms) +
                                " ms time budget (" + std::to_string(sum.expanded_nodes) +
                                " nodes expanded)");
    default:
      return finish(SearchStatus::kNoPath, "no path: every reachable state was expanded");
  }
}

}  // namespace gust::frontend
