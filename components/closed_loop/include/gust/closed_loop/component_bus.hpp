// ComponentBus: one component's view of a trial's LockstepBus, through which the fault
// plan acts on that component as the network and the OS would act on its process:
//   lossy inputs  every delivery of a matching topic to this component is dropped with a
//                 probability (a best-effort reader losing samples), from a seeded RNG;
//   freeze        no delivery, no timer tick, no publication (SIGSTOP); on thaw the newest
//                 sample of every subscription that arrived meanwhile is delivered (a keep-
//                 last-1 reader cache), then the timers run again;
//   kill          the component is gone: its handlers and timers never run again and its
//                 publications are dropped, so the trial may destroy it and build a fresh
//                 one (lost state) on a new ComponentBus.
// Deterministic: everything happens inside the LockstepBus's event order.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "gust/core/lockstep_bus.hpp"

namespace gust::closed_loop {

class ComponentBus final : public Bus {
 public:
  // `name` labels the component (the fault plan's `component`); `seed` seeds the loss RNG.
  ComponentBus(LockstepBus& bus, std::string name, uint64_t seed);
  ~ComponentBus() override;

  void timer(TimeNs period, std::function<void()> handler) override;
  TimeNs now() const override { return bus_.now(); }
  std::unique_ptr<ErasedPublisher> advertise_untyped(const TopicSpec& spec) override;
  void subscribe_untyped(const TopicSpec& spec, ErasedHandler handler) override;

  // Drop deliveries of `topic` (a resolved or relative name, or kAllSensorTopics) with
  // probability p in [0, 1]; 0 ends the loss.
  static constexpr const char* kAllSensorTopics = "*";
  void set_loss(const std::string& topic, double probability);
  void freeze();
  void thaw();  // delivers the newest sample of each subscription that arrived while frozen
  void kill();

  const std::string& name() const { return state_->name; }
  uint64_t dropped() const { return state_->dropped; }  // deliveries lost to set_loss

 private:
  struct Input {
    TopicSpec spec;
    ErasedHandler handler;
    double loss = 0.0;
    std::shared_ptr<void> held;  // newest sample while frozen
  };
  // Shared with every wrapped handler: a handler queued on the LockstepBus may run after
  // this ComponentBus is gone and must then do nothing.
  struct State {
    std::string name;
    bool alive = true, frozen = false;
    std::mt19937_64 rng;
    std::vector<Input> inputs;
    uint64_t dropped = 0;
  };
  class GatedPublisher;

  LockstepBus& bus_;
  std::shared_ptr<State> state_;
};

}  // namespace gust::closed_loop
