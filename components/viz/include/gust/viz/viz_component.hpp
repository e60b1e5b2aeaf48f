// VizComponent: feeds the viewer's Scene from the bus and hands the thinned JSON updates
// to a sink (the VizServer in gust_viz; a recorder in tests).
//
// Inputs (all optional; the page draws what arrives):
//   occupancy_map    the newest sample is kept and decoded (OccupancyView::parse) only when
//                    the map channel is due (SceneOptions::map_hz), so a 10 Hz map costs
//                    one decode per map update sent, not per sample. A map that does not
//                    parse is dropped and counted (the previous voxels stay).
//   odometry, ground_truth, reference_path, corridor, nmpc_prediction (with the safe
//   ellipsoids), external_force, planner_status, sim_events.
// Output: none on the bus. A timer at the highest configured channel rate calls
//   Scene::take_due(now) and passes every update to the sink, on the executor thread.
// Handlers never throw.
#pragma once

#include <functional>
#include <optional>

#include "gust/core/bus.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/viz/scene.hpp"

namespace gust::viz {

using UpdateSink = std::function<void(const SceneUpdate&)>;

struct VizCounters {
  uint64_t maps_received = 0;
  uint64_t maps_decoded = 0;
  uint64_t maps_dropped = 0;  // did not parse
  uint64_t messages_received = 0;
  uint64_t updates_sent = 0;
};

const char* to_string(msg::PlannerState s);
const char* to_string(msg::SimEventKind k);

class VizComponent {
 public:
  // Aborts on invalid options (SceneOptions::load validates).
  VizComponent(Bus& bus, const SceneOptions& options, UpdateSink sink);

  Scene& scene() { return scene_; }
  const Scene& scene() const { return scene_; }
  const VizCounters& counters() const { return counters_; }
  // Runs one timer tick now (tests, and a final flush before exit).
  void flush();

 private:
  void tick();
  void decode_map();

  Bus& bus_;
  Scene scene_;
  UpdateSink sink_;
  std::optional<msg::OccupancyMap> pending_map_;
  std::optional<TimeNs> last_decode_;
  VizCounters counters_;
};

}  // namespace gust::viz
