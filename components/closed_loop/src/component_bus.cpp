#include "gust/closed_loop/component_bus.hpp"

#include <utility>

namespace gust::closed_loop {

class ComponentBus::GatedPublisher final : public ErasedPublisher {
 public:
  GatedPublisher(std::unique_ptr<ErasedPublisher> inner, std::shared_ptr<State> state)
      : inner_(std::move(inner)), state_(std::move(state)) {}
  void publish(const void* msg) override {
    if (state_->alive && !state_->frozen) inner_->publish(msg);
  }
  int matched() const override { return inner_->matched(); }
  bool wait_for_acknowledgments(TimeNs timeout) override { return inner_->wait_for_acknowledgments(timeout); }

 private:
  std::unique_ptr<ErasedPublisher> inner_;
  std::shared_ptr<State> state_;
};

ComponentBus::ComponentBus(LockstepBus& bus, std::string name, uint64_t seed)
    : Bus(bus.vehicle()), bus_(bus), state_(std::make_shared<State>()) {
  state_->name = std::move(name);
  state_->rng.seed(seed);
}

ComponentBus::~ComponentBus() { state_->alive = false; }

void ComponentBus::timer(TimeNs period, std::function<void()> handler) {
  bus_.timer(period, [s = state_, h = std::move(handler)] {
    if (s->alive && !s->frozen) h();
  });
}

std::unique_ptr<ErasedPublisher> ComponentBus::advertise_untyped(const TopicSpec& spec) {
  return std::make_unique<GatedPublisher>(bus_.advertise_untyped(spec), state_);
}

void ComponentBus::subscribe_untyped(const TopicSpec& spec, ErasedHandler handler) {
  const size_t index = state_->inputs.size();
  state_->inputs.push_back(Input{spec, std::move(handler), 0.0, nullptr});
  bus_.subscribe_untyped(spec, [s = state_, index](const void* msg) {
    if (!s->alive) return;
    Input& in = s->inputs[index];
    if (s->frozen) {
      // A keep-last-1 reader cache: the newest sample waits for the thaw.
      const MessageType* type = in.spec.type;
      in.held = std::shared_ptr<void>(type->create(), [type](void* p) { type->destroy(p); });
      type->copy(msg, in.held.get());
      return;
    }
    if (in.loss > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(s->rng) < in.loss) {
      ++s->dropped;
      return;
    }
    in.handler(msg);
  });
}

void ComponentBus::set_loss(const std::string& topic, double probability) {
  const bool all_sensors = topic == kAllSensorTopics;
  const std::string resolved = all_sensors ? topic : resolve(topic);
  for (Input& in : state_->inputs)
    if (all_sensors ? in.spec.qos == QosClass::kSensor : in.spec.name == resolved) in.loss = probability;
}

void ComponentBus::freeze() { state_->frozen = true; }

void ComponentBus::thaw() {
  state_->frozen = false;
  for (size_t i = 0; i < state_->inputs.size(); ++i) {
    if (!state_->inputs[i].held) continue;
    bus_.schedule_at(bus_.now(), [s = state_, i, held = std::move(state_->inputs[i].held)] {
      if (s->alive && !s->frozen) s->inputs[i].handler(held.get());
    });
    state_->inputs[i].held.reset();
  }
}

void ComponentBus::kill() { state_->alive = false; }

}  // namespace gust::closed_loop
