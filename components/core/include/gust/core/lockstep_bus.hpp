// LockstepBus: runs any set of components inside one process on simulated time.
//
// Every publish and every timer tick is an event in one queue; run_until() pops them in
// order, sets now() to the event time and calls the handler. Ties have a fixed order
// (deliveries by publish order, then timers by registration order), so the same
// components with the same inputs and seeds produce bit-identical outputs on every
// run, as fast as the CPU allows. Delivery is lossless; a per-topic latency delays delivery (to model
// transport or sensor latency); kLatched topics replay their last sample to a late
// subscriber, like DDS transient-local.
//
// Exclusive ownership (types with Ownership::kExclusive, e.g. TrajectorySetpoint) is
// emulated per topic, decided when a writer publishes: its sample is delivered only if
// it is then the owner, i.e. the strongest writer (TopicSpec::ownership_strength) among
// those still advertised whose last sample is at most the type's ownership_deadline old
// (no deadline: for as long as they are advertised). At equal strengths the current owner
// keeps the topic, so the first writer to publish wins (Fast DDS breaks such ties by
// GUID instead). Samples of other writers are dropped and counted (ownership_drops()).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include "gust/core/bus.hpp"

namespace gust {

class LockstepBus final : public Bus {
 public:
  explicit LockstepBus(std::string vehicle = "uav1", TimeNs start_time = 0);
  ~LockstepBus() override;

  void timer(TimeNs period, std::function<void()> handler) override;
  TimeNs now() const override { return now_; }
  std::unique_ptr<ErasedPublisher> advertise_untyped(const TopicSpec& spec) override;
  void subscribe_untyped(const TopicSpec& spec, ErasedHandler handler) override;

  // One-shot call at time t (>= now()), e.g. a replayer publishing a recorded sample at its
  // original receive time. At equal times it runs after deliveries and before periodic
  // timers, in scheduling order.
  void schedule_at(TimeNs t, std::function<void()> handler);

  // Delivery latency for a topic (resolved or relative name), default 0.
  void set_latency(const std::string& topic, TimeNs latency);

  // Process every event with time <= t (or until stop()), then set now() to t.
  // Returns the number of events processed.
  uint64_t run_until(TimeNs t);
  uint64_t run_for(TimeNs dt) { return run_until(now_ + dt); }
  // Called from a handler: run_until returns after the current event.
  void stop() { stop_requested_ = true; }
  bool stopped() const { return stop_requested_; }

  uint64_t events_processed() const { return events_processed_; }
  uint64_t published(const std::string& topic) const;
  // Samples of an exclusive topic dropped because their writer was not the owner.
  uint64_t ownership_drops(const std::string& topic) const;

 private:
  struct Subscription {
    const MessageType* type;
    ErasedHandler handler;
  };
  struct Writer {
    int32_t strength = 0;
    bool advertised = true;  // false once its Publisher is gone
    bool has_written = false;
    TimeNs last_write = 0;
  };
  struct Topic {
    const MessageType* type = nullptr;
    std::vector<Subscription> subs;
    TimeNs latency = 0;
    bool latched = false;
    std::shared_ptr<void> last;  // latched sample
    uint64_t published = 0;
    // Exclusive ownership: every writer ever advertised (index = writer id), the owner.
    std::vector<Writer> writers;
    int owner = -1;
    uint64_t ownership_drops = 0;
  };
  struct Timer {
    TimeNs period;
    std::function<void()> handler;
  };
  struct Event {
    TimeNs time;
    uint64_t seq;
    // A delivery to one subscriber, a one-shot call, or a timer tick (timer >= 0).
    int timer = -1;
    Topic* topic = nullptr;
    size_t sub = 0;
    std::shared_ptr<void> msg;
    std::shared_ptr<std::function<void()>> once;
    // 0 delivery, 1 one-shot, 2 timer.
    int rank() const { return timer >= 0 ? 2 : (once ? 1 : 0); }
    // Order: time; at equal times deliveries (in publish order), then one-shots (in
    // scheduling order), then timer ticks (in timer registration order), as DdsBus runs
    // its queue before its timers.
    bool operator>(const Event& o) const {
      if (time != o.time) return time > o.time;
      if (rank() != o.rank()) return rank() > o.rank();
      return timer >= 0 ? timer > o.timer : seq > o.seq;
    }
  };
  class LockstepPublisher;

  Topic& topic(const std::string& resolved_name);
  Topic& typed_topic(const TopicSpec& spec);
  void push(Event e);
  void publish(Topic& t, int writer, const void* msg);
  bool owns(Topic& t, int writer);  // records the write; true if the writer owns t now

  TimeNs now_;
  uint64_t next_seq_ = 0;
  uint64_t events_processed_ = 0;
  bool stop_requested_ = false;
  std::map<std::string, std::unique_ptr<Topic>> topics_;
  std::deque<Timer> timers_;  // deque: a handler may add timers without moving itself
  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> queue_;
};

}  // namespace gust
