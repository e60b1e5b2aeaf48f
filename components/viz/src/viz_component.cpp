#include "gust/viz/viz_component.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <span>

#include "gust/core/log.hpp"
#include "gust/mapping/occupancy_view.hpp"

namespace gust::viz {

const char* to_string(msg::PlannerState s) {
  switch (s) {
    case msg::PLANNER_WAIT_GOAL: return "WAIT_GOAL";
    case msg::PLANNER_PLAN: return "PLAN";
    case msg::PLANNER_EXECUTE: return "EXECUTE";
    case msg::PLANNER_REPLAN: return "REPLAN";
    case msg::PLANNER_HOLD: return "HOLD";
    case msg::PLANNER_DONE: return "DONE";
  }
  return "UNKNOWN";
}

const char* to_string(msg::SimEventKind k) {
  switch (k) {
    case msg::SIM_STARTED: return "STARTED";
    case msg::SIM_COLLISION: return "COLLISION";
    case msg::SIM_GOAL_REACHED: return "GOAL_REACHED";
    case msg::SIM_TIMEOUT: return "TIMEOUT";
    case msg::SIM_FINISHED: return "FINISHED";
    case msg::SIM_INFO: return "INFO";
    case msg::SIM_TRACKING: return "TRACKING";
    case msg::SIM_FAILSAFE_HOLD: return "FAILSAFE_HOLD";
    case msg::SIM_FAILSAFE_LAND: return "FAILSAFE_LAND";
  }
  return "UNKNOWN";
}

namespace {
double max_rate(const SceneOptions& o) {
  return std::min(200.0, std::max({o.map_hz, o.pose_hz, o.trail_hz, o.prediction_hz, o.corridor_hz, o.path_hz,
                                   o.force_hz, o.status_hz}));
}
}  // namespace

VizComponent::VizComponent(Bus& bus, const SceneOptions& options, UpdateSink sink)
    : bus_(bus), scene_(options), sink_(std::move(sink)) {
  using msgs::to_eigen;
  bus_.subscribe<msg::OccupancyMap>("occupancy_map", [this](const msg::OccupancyMap& m) {
    ++counters_.maps_received;
    pending_map_ = m;
  });
  bus_.subscribe<msg::Odometry>("odometry", [this](const msg::Odometry& m) {
    ++counters_.messages_received;
    scene_.set_odometry(m.header().stamp_ns(), to_eigen(m.position()), to_eigen(m.velocity()),
                        to_eigen(m.orientation()).normalized());
  });
  bus_.subscribe<msg::GroundTruth>("ground_truth", [this](const msg::GroundTruth& m) {
    ++counters_.messages_received;
    scene_.set_ground_truth(m.header().stamp_ns(), to_eigen(m.position()), to_eigen(m.velocity()),
                            to_eigen(m.orientation()).normalized(), to_eigen(m.external_force()),
                            to_eigen(m.commanded_acceleration()), m.clearance());
  });
  bus_.subscribe<msg::ReferencePath>("reference_path", [this](const msg::ReferencePath& m) {
    ++counters_.messages_received;
    std::vector<Eigen::Vector3d> p;
    p.reserve(m.samples().size());
    for (const auto& s : m.samples()) p.push_back(to_eigen(s.position()));
    scene_.set_reference_path(m.header().stamp_ns(), m.path_id(), std::move(p));
  });
  bus_.subscribe<msg::Corridor>("corridor", [this](const msg::Corridor& m) {
    ++counters_.messages_received;
    std::vector<std::vector<Halfspace>> polytopes;
    polytopes.reserve(m.polytopes().size());
    for (const auto& poly : m.polytopes()) {
      std::vector<Halfspace> hs;
      hs.reserve(poly.halfspaces().size());
      for (const auto& h : poly.halfspaces()) hs.push_back(Halfspace{to_eigen(h.normal()), h.offset()});
      polytopes.push_back(std::move(hs));
    }
    scene_.set_corridor(m.header().stamp_ns(), m.path_id(), m.revision(), std::move(polytopes));
  });
  bus_.subscribe<msg::NmpcPrediction>("nmpc_prediction", [this](const msg::NmpcPrediction& m) {
    ++counters_.messages_received;
    std::vector<PredictionStage> stages;
    stages.reserve(m.stages().size());
    for (const auto& s : m.stages()) stages.push_back(PredictionStage{to_eigen(s.position()), s.safe_ellipsoid()});
    scene_.set_prediction(m.header().stamp_ns(), m.path_id(), m.dt(), std::move(stages));
  });
  bus_.subscribe<msg::ExternalForce>("external_force", [this](const msg::ExternalForce& m) {
    ++counters_.messages_received;
    scene_.set_force_estimate(m.header().stamp_ns(), to_eigen(m.force()), to_eigen(m.sigma()), m.valid());
  });
  bus_.subscribe<msg::PlannerStatus>("planner_status", [this](const msg::PlannerStatus& m) {
    ++counters_.messages_received;
    scene_.set_planner_state(m.header().stamp_ns(), to_string(m.state()), m.reason(), m.replans());
  });
  bus_.subscribe<msg::SimEvent>("sim_events", [this](const msg::SimEvent& m) {
    ++counters_.messages_received;
    scene_.add_event(m.header().stamp_ns(), to_string(m.kind()), m.description(), to_eigen(m.position()));
  });
  bus_.timer(from_hz(max_rate(options)), [this] { tick(); });
}

void VizComponent::decode_map() {
  const msg::OccupancyMap& m = *pending_map_;
  const Eigen::Vector3d lo = msgs::to_eigen(m.min_bound()), hi = msgs::to_eigen(m.max_bound());
  std::string error;
  std::optional<mapping::OccupancyView> view;
  try {
    if (std::isfinite(m.resolution()) && lo.allFinite() && hi.allFinite())
      view = mapping::OccupancyView::parse(std::span<const uint8_t>(m.octomap_binary()), m.resolution(), lo, hi,
                                           mapping::OccupancyPolicy{}, &error);
    else
      error = "non-finite resolution or bounds";
  } catch (const std::exception& e) {  // e.g. bad_alloc on an absurd window
    error = e.what();
  }
  if (!view) {
    ++counters_.maps_dropped;
    if (counters_.maps_dropped == 1 || counters_.maps_dropped % 100 == 0)
      spdlog::warn("viz: dropped occupancy_map revision {}: {} ({} dropped so far)", m.revision(), error,
                   counters_.maps_dropped);
  } else {
    ++counters_.maps_decoded;
    scene_.set_map(m.header().stamp_ns(), m.revision(), view->resolution(),
                   view->occupied_centers_in_box(view->min_bound(), view->max_bound()), view->min_bound(),
                   view->max_bound());
  }
  pending_map_.reset();
}

void VizComponent::tick() {
  const TimeNs now = bus_.now();
  if (pending_map_ && (!last_decode_ || now - *last_decode_ >= from_hz(scene_.options().map_hz) ||
                       now < *last_decode_)) {
    last_decode_ = now;
    decode_map();
  }
  for (auto& u : scene_.take_due(now)) {
    ++counters_.updates_sent;
    if (sink_) sink_(u);
  }
}

void VizComponent::flush() { tick(); }

}  // namespace gust::viz
