// The simulator's samples as Gust messages, stamped epoch + sample time: shared by
// SimComponent (gust_sim) and the PX4-like peer of tests/px4, which flies the same
// vehicle behind PX4's topics and still gives Gust its depth camera and the evaluation
// topics.
#pragma once

#include "gust/msgs/messages.hpp"
#include "gust/sim/simulator.hpp"

namespace gust::sim {

msg::PointCloud to_point_cloud_msg(const DepthCloud& c, TimeNs epoch, uint32_t seq);
msg::GroundTruth to_ground_truth_msg(const GroundTruthSample& s, TimeNs epoch, uint32_t seq);
msg::SimEvent to_sim_event_msg(const SimEvent& e, TimeNs epoch, uint32_t seq);

}  // namespace gust::sim
