#include "gust/core/lockstep_bus.hpp"

#include <stdexcept>

namespace gust {

class LockstepBus::LockstepPublisher final : public ErasedPublisher {
 public:
  LockstepPublisher(LockstepBus* bus, Topic* topic, int32_t strength)
      : bus_(bus), topic_(topic), writer_(static_cast<int>(topic->writers.size())) {
    topic_->writers.push_back(Writer{strength, true, false, 0});
  }
  ~LockstepPublisher() override { topic_->writers[static_cast<size_t>(writer_)].advertised = false; }
  void publish(const void* msg) override { bus_->publish(*topic_, writer_, msg); }
  int matched() const override { return static_cast<int>(topic_->subs.size()); }
  // Delivery is lossless and in-process: nothing to wait for.
  bool wait_for_acknowledgments(TimeNs) override { return true; }

 private:
  LockstepBus* bus_;
  Topic* topic_;
  int writer_;
};

LockstepBus::LockstepBus(std::string vehicle, TimeNs start_time)
    : Bus(std::move(vehicle)), now_(start_time) {}

LockstepBus::~LockstepBus() = default;

LockstepBus::Topic& LockstepBus::topic(const std::string& name) {
  auto& slot = topics_[name];
  if (!slot) slot = std::make_unique<Topic>();
  return *slot;
}

LockstepBus::Topic& LockstepBus::typed_topic(const TopicSpec& spec) {
  Topic& t = topic(spec.name);
  if (t.type == nullptr) {
    t.type = spec.type;
  } else if (t.type != spec.type) {
    // Wiring error at setup time, same as DDS refusing a topic with two types.
    throw std::logic_error("LockstepBus: topic '" + spec.name + "' used with type " +
                           spec.type->name + " but it carries " + t.type->name);
  }
  if (spec.qos == QosClass::kLatched) t.latched = true;
  return t;
}

void LockstepBus::timer(TimeNs period, std::function<void()> handler) {
  if (period <= 0) throw std::invalid_argument("LockstepBus::timer: period must be > 0");
  timers_.push_back(Timer{period, std::move(handler)});
  Event e;
  e.time = now_ + period;
  e.timer = static_cast<int>(timers_.size()) - 1;
  push(std::move(e));
}

void LockstepBus::schedule_at(TimeNs t, std::function<void()> handler) {
  if (t < now_) throw std::invalid_argument("LockstepBus::schedule_at: time is in the past");
  Event e;
  e.time = t;
  e.once = std::make_shared<std::function<void()>>(std::move(handler));
  push(std::move(e));
}

std::unique_ptr<ErasedPublisher> LockstepBus::advertise_untyped(const TopicSpec& spec) {
  return std::make_unique<LockstepPublisher>(this, &typed_topic(spec), spec.ownership_strength);
}

void LockstepBus::subscribe_untyped(const TopicSpec& spec, ErasedHandler handler) {
  Topic& t = typed_topic(spec);
  t.subs.push_back(Subscription{spec.type, std::move(handler)});
  if (t.latched && t.last && spec.qos == QosClass::kLatched) {
    Event e;
    e.time = now_ + t.latency;
    e.topic = &t;
    e.sub = t.subs.size() - 1;
    e.msg = t.last;
    push(std::move(e));
  }
}

void LockstepBus::set_latency(const std::string& name, TimeNs latency) {
  if (latency < 0) throw std::invalid_argument("LockstepBus::set_latency: latency must be >= 0");
  topic(resolve(name)).latency = latency;
}

uint64_t LockstepBus::published(const std::string& name) const {
  auto it = topics_.find(resolve(name));
  return it == topics_.end() ? 0 : it->second->published;
}

uint64_t LockstepBus::ownership_drops(const std::string& name) const {
  auto it = topics_.find(resolve(name));
  return it == topics_.end() ? 0 : it->second->ownership_drops;
}

bool LockstepBus::owns(Topic& t, int writer) {
  Writer& w = t.writers[static_cast<size_t>(writer)];
  w.has_written = true;
  w.last_write = now_;
  if (t.owner != writer && t.owner >= 0) {
    const Writer& o = t.writers[static_cast<size_t>(t.owner)];
    const TimeNs deadline = t.type->ownership_deadline;
    const bool owner_live = o.advertised && o.has_written && (deadline <= 0 || now_ - o.last_write <= deadline);
    if (owner_live && o.strength >= w.strength) return false;
  }
  t.owner = writer;
  return true;
}

void LockstepBus::push(Event e) {
  e.seq = next_seq_++;
  queue_.push(std::move(e));
}

void LockstepBus::publish(Topic& t, int writer, const void* msg) {
  ++t.published;
  if (t.type->ownership == Ownership::kExclusive && !owns(t, writer)) {
    ++t.ownership_drops;
    return;
  }
  if (t.subs.empty() && !t.latched) return;
  // One copy shared by every subscriber: handlers see it as const.
  const MessageType* type = t.type;
  std::shared_ptr<void> copy(type->create(), [type](void* p) { type->destroy(p); });
  type->copy(msg, copy.get());
  if (t.latched) t.last = copy;
  for (size_t i = 0; i < t.subs.size(); ++i) {
    Event e;
    e.time = now_ + t.latency;
    e.topic = &t;
    e.sub = i;
    e.msg = copy;
    push(std::move(e));
  }
}

uint64_t LockstepBus::run_until(TimeNs t_end) {
  stop_requested_ = false;
  uint64_t n = 0;
  while (!queue_.empty() && queue_.top().time <= t_end && !stop_requested_) {
    Event e = queue_.top();
    queue_.pop();
    now_ = e.time;
    if (e.timer >= 0) {
      // Re-arm first so a timer handler that publishes keeps its order relative to the
      // next tick deterministic.
      Event next;
      next.time = e.time + timers_[e.timer].period;
      next.timer = e.timer;
      push(std::move(next));
      timers_[e.timer].handler();
    } else if (e.once) {
      (*e.once)();
    } else {
      e.topic->subs[e.sub].handler(e.msg.get());
    }
    ++n;
    ++events_processed_;
  }
  if (!stop_requested_ && now_ < t_end) now_ = t_end;
  return n;
}

}  // namespace gust
