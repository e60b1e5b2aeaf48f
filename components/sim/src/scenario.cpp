#include "gust/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <unordered_map>

#include "gust/core/math.hpp"

namespace gust::sim {

namespace {

constexpr uint64_t kForestStream = 1;

Rule<Eigen::Vector3d> positive_vec() {
  return [](const Eigen::Vector3d& v) {
    return (v.array() > 0).all() ? std::string{} : std::string{"components > 0"};
  };
}

Rule<double> open_range(double lo, double hi) {
  return [lo, hi](const double& v) {
    return (v > lo && v < hi) ? std::string{}
                              : "a value in (" + std::to_string(lo) + ", " + std::to_string(hi) + ")";
  };
}

Eigen::Vector2d vec2(const ConfigNode& n, const std::string& key,
                     const std::optional<Eigen::Vector2d>& fallback) {
  if (!n.has(key)) {
    if (!fallback) n.required<std::vector<double>>(key);  // throws "required key is missing"
    n.get<std::vector<double>>(key, {});                  // mark the key as known
    return *fallback;
  }
  const auto v = n.get<std::vector<double>>(key, {});
  if (v.size() != 2) n.fail(key, "expected a list of 2 finite numbers [x, y], got " +
                                     std::to_string(v.size()) + " numbers");
  return {v[0], v[1]};
}

void check_less(const ConfigNode& n, const std::string& key, const Eigen::VectorXd& lo,
                const Eigen::VectorXd& hi, const std::string& lo_name) {
  for (int i = 0; i < lo.size(); ++i)
    if (!(lo[i] < hi[i])) n.fail(key, "must be > " + lo_name + " on every axis (axis " +
                                          std::to_string(i) + ": " + std::to_string(hi[i]) +
                                          " <= " + std::to_string(lo[i]) + ")");
}

GustParams load_gust(const ConfigNode& n) {
  GustParams g;
  g.amplitude = n.get<Eigen::Vector3d>("amplitude", g.amplitude);
  g.frequency_hz = n.get<double>("frequency_hz", g.frequency_hz, non_negative());
  g.phase_rad = n.get<double>("phase_deg", 0.0) * M_PI / 180.0;
  g.turbulence_sigma = n.get<Eigen::Vector3d>("turbulence_sigma", g.turbulence_sigma, non_negative_vec());
  g.turbulence_tau_s = n.get<double>("turbulence_tau_s", g.turbulence_tau_s, positive());
  return g;
}

void load_world(const ConfigNode& root, Scenario* s) {
  const ConfigNode w = root.child("world");
  s->world.bounds_min = w.get<Eigen::Vector3d>("min", s->world.bounds_min);
  s->world.bounds_max = w.get<Eigen::Vector3d>("max", s->world.bounds_max);
  check_less(w, "max", s->world.bounds_min, s->world.bounds_max, "world.min");
  s->world.ground = w.get<bool>("ground", true);

  for (const ConfigNode& o : root.list("obstacles")) {
    const std::string type = o.required<std::string>("type", one_of({"box", "cylinder", "wall"}));
    if (type == "box") {
      const auto lo = o.required<Eigen::Vector3d>("min");
      const auto hi = o.required<Eigen::Vector3d>("max");
      check_less(o, "max", lo, hi, "min");
      s->world.boxes.push_back({0.5 * (lo + hi), 0.5 * (hi - lo), 0.0});
    } else if (type == "cylinder") {
      Cylinder c;
      c.center = vec2(o, "center", std::nullopt);
      c.radius = o.required<double>("radius", positive());
      c.z_min = o.get<double>("z_min", 0.0);
      c.z_max = o.required<double>("z_max");
      if (!(c.z_max > c.z_min)) o.fail("z_max", "must be > z_min");
      s->world.cylinders.push_back(c);
    } else {
      const Eigen::Vector2d a = vec2(o, "from", std::nullopt);
      const Eigen::Vector2d b = vec2(o, "to", std::nullopt);
      const double thickness = o.required<double>("thickness", positive());
      const double height = o.required<double>("height", positive());
      const double base = o.get<double>("base_z", 0.0);
      const double len = (b - a).norm();
      if (!(len > 1e-6)) o.fail("to", "must differ from 'from' (a wall needs a length)");
      const Eigen::Vector2d mid = 0.5 * (a + b);
      s->world.boxes.push_back({Eigen::Vector3d(mid.x(), mid.y(), base + 0.5 * height),
                                Eigen::Vector3d(0.5 * len, 0.5 * thickness, 0.5 * height),
                                std::atan2(b.y() - a.y(), b.x() - a.x())});
    }
  }
}

void load_forest(const ConfigNode& root, Scenario* s) {
  const ConfigNode f = root.child("forest");
  ForestParams& p = s->forest;
  p.count = f.get<int>("count", 0, in_range(0, 10000));
  p.radius_min_m = f.get<double>("radius_min_m", p.radius_min_m, positive());
  p.radius_max_m = f.get<double>("radius_max_m", p.radius_max_m, positive());
  if (p.radius_max_m < p.radius_min_m) f.fail("radius_max_m", "must be >= radius_min_m");
  p.height_m = f.get<double>("height_m", p.height_m, positive());
  p.base_z_m = f.get<double>("base_z_m", p.base_z_m);
  p.region_min = vec2(f, "region_min", p.region_min);
  p.region_max = vec2(f, "region_max", p.region_max);
  check_less(f, "region_max", p.region_min, p.region_max, "region_min");
  p.min_gap_m = f.get<double>("min_gap_m", p.min_gap_m, non_negative());
  p.keep_out_m = f.get<double>("keep_out_m", p.keep_out_m, non_negative());
  if (f.has("seed"))
    p.seed = static_cast<uint64_t>(
        f.get<int64_t>("seed", 0, in_range<int64_t>(0, std::numeric_limits<int64_t>::max())));
}

void load_forces(const ConfigNode& root, Scenario* s) {
  const ConfigNode f = root.child("forces");
  std::set<std::string> names;
  for (const ConfigNode& z : f.list("zones")) {
    ForceZone zone;
    zone.name = z.required<std::string>("name");
    if (!names.insert(zone.name).second) z.fail("name", "duplicate zone name '" + zone.name + "'");
    zone.min = z.required<Eigen::Vector3d>("min");
    zone.max = z.required<Eigen::Vector3d>("max");
    check_less(z, "max", zone.min, zone.max, "min");
    zone.force = z.required<Eigen::Vector3d>("force");
    zone.ramp_s = z.get<double>("ramp_s", zone.ramp_s, non_negative());
    zone.active_from_s = z.get<double>("active_from_s", zone.active_from_s, non_negative());
    zone.gust = load_gust(z.child("gust"));
    s->forces.zones.push_back(zone);
  }
  const ConfigNode w = f.child("wind");
  s->forces.wind_force = w.get<Eigen::Vector3d>("force", s->forces.wind_force);
  s->forces.wind_gust = load_gust(w.child("gust"));
  const ConfigNode p = f.child("payload");
  s->forces.payload.mass_kg = p.get<double>("mass_kg", 0.0, non_negative());
  s->forces.payload.force = p.get<Eigen::Vector3d>("force", s->forces.payload.force);
}

void load_vehicle_params(const ConfigNode& v, const Scenario* s, VehicleParams& p) {
  p.mass_kg = v.get<double>("mass_kg", p.mass_kg, positive());
  p.arm_length_m = v.get<double>("arm_length_m", p.arm_length_m, positive());
  p.inertia_kgm2 = v.get<Eigen::Vector3d>("inertia_kgm2", p.inertia_kgm2, positive_vec());
  p.thrust_coefficient = v.get<double>("thrust_coefficient", p.thrust_coefficient, positive());
  p.moment_constant_m = v.get<double>("moment_constant_m", p.moment_constant_m, positive());
  p.motor_time_constant_up_s = v.get<double>("motor_time_constant_up_s", p.motor_time_constant_up_s, positive());
  p.motor_time_constant_down_s =
      v.get<double>("motor_time_constant_down_s", p.motor_time_constant_down_s, positive());
  p.rotor_speed_min = v.get<double>("rotor_speed_min", p.rotor_speed_min, non_negative());
  p.rotor_speed_max = v.get<double>("rotor_speed_max", p.rotor_speed_max, positive());
  if (!(p.rotor_speed_max > p.rotor_speed_min)) v.fail("rotor_speed_max", "must be > rotor_speed_min");
  p.drag_coefficient = v.get<double>("drag_coefficient", p.drag_coefficient, non_negative());
  p.ellipsoid_radius_m = v.get<double>("ellipsoid_radius_m", p.ellipsoid_radius_m, positive());
  p.ellipsoid_half_height_m = v.get<double>("ellipsoid_half_height_m", p.ellipsoid_half_height_m, positive());
  const double max_thrust = 4.0 * p.thrust_coefficient * p.rotor_speed_max * p.rotor_speed_max;
  const double weight = (p.mass_kg + s->forces.payload.mass_kg) * kGravity;
  if (max_thrust < 1.2 * weight)
    v.fail("rotor_speed_max", "the rotors' maximum thrust " + std::to_string(max_thrust) +
                                  " N is below 1.2 x the weight with payload (" +
                                  std::to_string(weight) + " N)");
}

void load_vehicle(const ConfigNode& root, Scenario* s) {
  load_vehicle_params(root.child("vehicle"), s, s->vehicle);
  s->model = s->vehicle;
  load_vehicle_params(root.child("vehicle_model"), s, s->model);
}

void load_autopilot(const ConfigNode& root, Scenario* s) {
  const ConfigNode a = root.child("autopilot");
  AutopilotParams& p = s->autopilot;
  p.kp = a.get<Eigen::Vector3d>("kp", p.kp, positive_vec());
  p.kv = a.get<Eigen::Vector3d>("kv", p.kv, positive_vec());
  p.k_attitude = a.get<Eigen::Vector3d>("k_attitude", p.k_attitude, positive_vec());
  p.k_rate = a.get<Eigen::Vector3d>("k_rate", p.k_rate, positive_vec());
  p.max_tilt_deg = a.get<double>("max_tilt_deg", p.max_tilt_deg, in_range(1.0, 80.0));
  p.max_body_rate = a.get<double>("max_body_rate", p.max_body_rate, positive());
  p.drag_compensation = a.get<bool>("drag_compensation", p.drag_compensation);
  p.observer = a.get<bool>("observer", p.observer);
  p.observer_time_constant_s = a.get<double>("observer_time_constant_s", p.observer_time_constant_s, positive());
  p.observer_limit = a.get<double>("observer_limit", p.observer_limit, positive());
  // Setpoint-loss timeouts are the vehicle's (gust_sim's setpoint_guard section) now.
  for (const char* moved : {"hold_timeout_s", "land_timeout_s"})
    if (a.has(moved))
      a.fail(moved, "moved to gust_sim's config: setpoint_guard.setpoint_timeout_s / setpoint_guard.land_timeout_s");
  p.max_extrapolation_s = a.get<double>("max_extrapolation_s", p.max_extrapolation_s, positive());
  p.land_speed_mps = a.get<double>("land_speed_mps", p.land_speed_mps, positive());
}

void load_sensors(const ConfigNode& root, Scenario* s) {
  const ConfigNode n = root.child("sensors");
  const Rule<double> rate = in_range(0.1, 10000.0);
  {
    const ConfigNode c = n.child("imu");
    ImuParams& p = s->sensors.imu;
    p.rate_hz = c.get<double>("rate_hz", p.rate_hz, rate);
    // White noise as a density or as a per-sample sigma, not both.
    auto noise = [&](const std::string& what, double fallback) {
      const std::string dk = what + "_noise_density", sk = what + "_noise_sigma";
      if (c.has(dk) && c.has(sk)) c.fail(sk, "give either " + dk + " or " + sk + ", not both");
      const double d = c.get<double>(dk, fallback, non_negative());
      if (c.has(sk)) return c.get<double>(sk, 0.0, non_negative()) / std::sqrt(p.rate_hz);
      c.get<double>(sk, 0.0);
      return d;
    };
    p.accel_noise_density = noise("accel", p.accel_noise_density);
    p.gyro_noise_density = noise("gyro", p.gyro_noise_density);
    p.accel_bias_random_walk = c.get<double>("accel_bias_random_walk", p.accel_bias_random_walk, non_negative());
    p.gyro_bias_random_walk = c.get<double>("gyro_bias_random_walk", p.gyro_bias_random_walk, non_negative());
    p.accel_bias_initial = c.get<Eigen::Vector3d>("accel_bias_initial", p.accel_bias_initial);
    p.gyro_bias_initial = c.get<Eigen::Vector3d>("gyro_bias_initial", p.gyro_bias_initial);
  }
  {
    const ConfigNode c = n.child("rotor_speeds");
    RotorSpeedParams& p = s->sensors.rotor_speeds;
    p.rate_hz = c.get<double>("rate_hz", p.rate_hz, rate);
    p.noise_sigma = c.get<double>("noise_sigma", p.noise_sigma, non_negative());
  }
  {
    const ConfigNode c = n.child("pose");
    PoseParams& p = s->sensors.pose;
    p.rate_hz = c.get<double>("rate_hz", p.rate_hz, rate);
    p.position_sigma = c.get<double>("position_sigma", p.position_sigma, non_negative());
    p.attitude_sigma = c.get<double>("attitude_sigma", p.attitude_sigma, non_negative());
    p.latency_s = c.get<double>("latency_s", p.latency_s, in_range(0.0, 1.0));
  }
  {
    const ConfigNode c = n.child("depth");
    DepthParams& p = s->sensors.depth;
    p.enabled = c.get<bool>("enabled", p.enabled);
    p.rate_hz = c.get<double>("rate_hz", p.rate_hz, rate);
    p.camera.width = c.get<int>("width", p.camera.width, in_range(1, 4096));
    p.camera.height = c.get<int>("height", p.camera.height, in_range(1, 4096));
    p.camera.fov_h_deg = c.get<double>("fov_h_deg", p.camera.fov_h_deg, open_range(0.0, 170.0));
    p.camera.fov_v_deg = c.get<double>("fov_v_deg", p.camera.fov_v_deg, open_range(0.0, 170.0));
    p.camera.range_min = c.get<double>("range_min_m", p.camera.range_min, non_negative());
    p.camera.range_max = c.get<double>("range_max_m", p.camera.range_max, positive());
    if (!(p.camera.range_max > p.camera.range_min)) c.fail("range_max_m", "must be > range_min_m");
    p.noise_sigma = c.get<double>("noise_sigma", p.noise_sigma, non_negative());
    p.mount_position = c.get<Eigen::Vector3d>("mount_position", p.mount_position);
    p.mount_pitch_deg = c.get<double>("mount_pitch_deg", p.mount_pitch_deg, in_range(-90.0, 90.0));
  }
  {
    const ConfigNode c = n.child("ground_truth");
    s->sensors.ground_truth.rate_hz = c.get<double>("rate_hz", s->sensors.ground_truth.rate_hz, rate);
  }
}

void load_reference(const ConfigNode& root, Scenario* s) {
  if (!root.has("reference")) {
    root.child("reference");
    return;
  }
  const ConfigNode r = root.child("reference");
  r.required<std::string>("type", one_of({"ellipse"}));
  EllipseReference e;
  e.center = r.required<Eigen::Vector3d>("center");
  const Eigen::Vector2d ax = vec2(r, "semi_axes", std::nullopt);
  if (!(ax.x() > 0 && ax.y() > 0)) r.fail("semi_axes", "both semi-axes must be > 0");
  e.semi_axis_x = ax.x();
  e.semi_axis_y = ax.y();
  e.speed = r.required<double>("speed", positive());
  e.ramp_s = r.get<double>("ramp_s", e.ramp_s, non_negative());
  e.laps = r.get<int>("laps", e.laps, in_range(1, 1000));
  e.start_s = r.get<double>("start_s", e.start_s, non_negative());
  s->reference = e;
}

// The body ellipsoid (level, at the given yaw) must be free at the start and every goal.
void check_free(const ConfigNode& n, const std::string& key, const World& world,
                const VehicleParams& v, const Eigen::Vector3d& p, double yaw) {
  if (!world.in_bounds(p)) n.fail(key, "is outside the world bounds");
  const Clearance c = world.clearance_ellipsoid(p, rot_z(yaw), v.ellipsoid_radius_m,
                                                v.ellipsoid_half_height_m);
  if (c.distance <= 0)
    n.fail(key, std::string("the body ellipsoid there touches ") +
                    (c.obstacle == kGroundIndex ? "the ground" : "obstacle #" + std::to_string(c.obstacle)));
}

}  // namespace

double EllipseReference::duration_s() const {
  const double a = semi_axis_x, b = semi_axis_y;
  const double perimeter = M_PI * (3.0 * (a + b) - std::sqrt((3.0 * a + b) * (a + 3.0 * b)));
  return laps * perimeter / speed + ramp_s;
}

Setpoint ellipse_setpoint(const EllipseReference& e, TimeNs t) {
  const double a = e.semi_axis_x, b = e.semi_axis_y;
  const double total = e.duration_s();
  const double w = 2.0 * M_PI * e.laps / (total - e.ramp_s);  // cruise angular rate
  const double theta_end = 2.0 * M_PI * e.laps;
  const double tau = std::clamp(to_sec(t) - e.start_s, 0.0, total);
  double th, thd, thdd;
  if (e.ramp_s > 0 && tau < e.ramp_s) {
    th = 0.5 * w * tau * tau / e.ramp_s;
    thd = w * tau / e.ramp_s;
    thdd = w / e.ramp_s;
  } else if (e.ramp_s > 0 && tau > total - e.ramp_s) {
    const double rem = total - tau;
    th = theta_end - 0.5 * w * rem * rem / e.ramp_s;
    thd = w * rem / e.ramp_s;
    thdd = -w / e.ramp_s;
  } else {
    th = w * (tau - 0.5 * e.ramp_s);
    thd = w;
    thdd = 0.0;
  }
  if (to_sec(t) - e.start_s <= 0 || to_sec(t) - e.start_s >= total) thdd = 0.0;
  const Eigen::Vector3d dp(-a * std::sin(th), b * std::cos(th), 0.0);
  const Eigen::Vector3d ddp(-a * std::cos(th), -b * std::sin(th), 0.0);
  Setpoint sp;
  sp.stamp = t;
  sp.position = e.center + Eigen::Vector3d(a * std::cos(th), b * std::sin(th), 0.0);
  sp.velocity = dp * thd;
  sp.acceleration = ddp * thd * thd + dp * thdd;
  sp.yaw = std::atan2(dp.y(), dp.x());
  sp.yaw_rate = a * b / (a * a * std::sin(th) * std::sin(th) + b * b * std::cos(th) * std::cos(th)) * thd;
  return sp;
}

std::vector<Cylinder> generate_forest(const ForestParams& params, uint64_t seed,
                                      const std::vector<Eigen::Vector3d>& keep_out_points) {
  std::mt19937_64 rng(derive_seed(seed, kForestStream));
  std::uniform_real_distribution<double> ux(params.region_min.x(), params.region_max.x());
  std::uniform_real_distribution<double> uy(params.region_min.y(), params.region_max.y());
  std::uniform_real_distribution<double> ur(params.radius_min_m, params.radius_max_m);
  std::vector<Cylinder> trees;
  // Trees binned on cells no smaller than the largest centre distance that conflicts, so a
  // candidate is tested against the 3 x 3 cells around it only: the work stays linear in
  // the attempts, whatever the count (a scenario may ask for 10000 trees).
  const double cell = 2.0 * params.radius_max_m + params.min_gap_m;
  // Bin index along one axis, clamped so that any finite region converts (far bins may
  // then share a key, which only costs extra distance tests).
  const auto bin = [&](double d) { return static_cast<int64_t>(std::clamp(std::floor(d / cell), -1e15, 1e15)); };
  const auto key = [](int64_t i, int64_t j) { return (static_cast<uint64_t>(i) << 32) ^ static_cast<uint32_t>(j); };
  std::unordered_map<uint64_t, std::vector<size_t>> bins;
  // A region that holds no more trees stops the search (every later attempt would fail).
  constexpr int kMaxConsecutiveRejects = 50000;
  const int max_attempts = 2000 * std::max(1, params.count);
  int rejects = 0;
  for (int attempt = 0; attempt < max_attempts && static_cast<int>(trees.size()) < params.count &&
                        rejects < kMaxConsecutiveRejects;
       ++attempt) {
    Cylinder c;
    c.center = Eigen::Vector2d(ux(rng), uy(rng));
    c.radius = ur(rng);
    c.z_min = params.base_z_m;
    c.z_max = params.base_z_m + params.height_m;
    bool ok = true;
    for (const auto& k : keep_out_points)
      if ((k.head<2>() - c.center).norm() < c.radius + params.keep_out_m) ok = false;
    const int64_t bi = bin(c.center.x() - params.region_min.x()), bj = bin(c.center.y() - params.region_min.y());
    for (int64_t i = bi - 1; ok && i <= bi + 1; ++i)
      for (int64_t j = bj - 1; ok && j <= bj + 1; ++j) {
        const auto it = bins.find(key(i, j));
        if (it == bins.end()) continue;
        for (const size_t t : it->second)
          if ((trees[t].center - c.center).norm() < trees[t].radius + c.radius + params.min_gap_m) ok = false;
      }
    if (!ok) {
      ++rejects;
      continue;
    }
    rejects = 0;
    bins[key(bi, bj)].push_back(trees.size());
    trees.push_back(c);
  }
  return trees;
}

ForceZone* find_zone(Scenario* scenario, const std::string& name) {
  for (auto& z : scenario->forces.zones)
    if (z.name == name) return &z;
  return nullptr;
}

Scenario load_scenario(const ConfigNode& root, std::optional<uint64_t> seed_override) {
  Scenario s;
  s.origin = root.origin();
  s.name = root.required<std::string>("name");
  s.seed = static_cast<uint64_t>(
      root.get<int64_t>("seed", 0, in_range<int64_t>(0, std::numeric_limits<int64_t>::max())));
  if (seed_override) s.seed = *seed_override;
  s.time_limit_s = root.get<double>("time_limit_s", s.time_limit_s, positive());
  s.goal_tolerance_m = root.get<double>("goal_tolerance_m", s.goal_tolerance_m, positive());

  load_world(root, &s);
  load_forces(root, &s);  // before the vehicle: the payload enters its thrust check
  load_vehicle(root, &s);
  load_autopilot(root, &s);
  load_sensors(root, &s);
  s.physics.rate_hz = root.child("physics").get<double>("rate_hz", s.physics.rate_hz, in_range(500.0, 100000.0));
  load_reference(root, &s);

  const ConfigNode st = root.child("start");
  s.start_position = st.get<Eigen::Vector3d>("position", s.start_position);
  s.start_yaw = st.get<double>("yaw_deg", 0.0, in_range(-360.0, 360.0)) * M_PI / 180.0;
  const std::vector<ConfigNode> goal_nodes = root.list("goals");
  for (const ConfigNode& g : goal_nodes) s.goals.push_back(g.required<Eigen::Vector3d>("position"));

  load_forest(root, &s);
  if (s.forest.count > 0) {
    std::vector<Eigen::Vector3d> keep = s.goals;
    keep.push_back(s.start_position);
    const uint64_t fseed = seed_override ? *seed_override : s.forest.seed.value_or(s.seed);
    const auto trees = generate_forest(s.forest, fseed, keep);
    if (static_cast<int>(trees.size()) < s.forest.count)
      root.child("forest").fail("count", "could place only " + std::to_string(trees.size()) + " of " +
                                             std::to_string(s.forest.count) +
                                             " trees with these gaps in this region");
    s.world.cylinders.insert(s.world.cylinders.end(), trees.begin(), trees.end());
    s.forest_trees = static_cast<int>(trees.size());
  }

  const World world(s.world);
  check_free(st, "position", world, s.vehicle, s.start_position, s.start_yaw);
  for (size_t i = 0; i < s.goals.size(); ++i)
    check_free(goal_nodes[i], "position", world, s.vehicle, s.goals[i], 0.0);
  return s;
}

Scenario load_scenario_file(const std::string& path, std::optional<uint64_t> seed_override) {
  const ConfigNode root = ConfigNode::load_file(path);
  Scenario s = load_scenario(root, seed_override);
  root.finish();
  return s;
}

Scenario load_scenario_string(const std::string& yaml, const std::string& origin,
                              std::optional<uint64_t> seed_override) {
  const ConfigNode root = ConfigNode::load_string(yaml, origin);
  Scenario s = load_scenario(root, seed_override);
  root.finish();
  return s;
}

}  // namespace gust::sim
