// The Bus: the only thing a component sees of the outside world.
//
// A component receives a Bus& at construction, advertises its outputs, subscribes its
// inputs and registers timers there, and is then called back from ONE executor thread:
// it never creates threads, never sleeps and never reads a clock (time comes from
// now() and from message stamps). Two implementations:
//   DdsBus       (gust/core/dds_bus.hpp)      real processes on Fast DDS, wall-clock time;
//   LockstepBus  (gust/core/lockstep_bus.hpp) any set of components in one process on
//                                             simulated time, deterministic.
// The same component code runs on both. A Bus must outlive every component and
// Publisher built on it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "gust/core/time.hpp"

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace gust {

// Delivery classes; DdsBus maps them to QoS, LockstepBus emulates what matters.
enum class QosClass {
  kSensor,   // best effort, keep last, volatile: high-rate streams where the newest wins
  kLatched,  // reliable, transient local, keep last 1: goals, paths, corridors, maps, status
  kCommand,  // reliable, keep last, volatile: setpoints and per-cycle reports
};
const char* to_string(QosClass q);

// Who may update a topic for its subscribers (DDS OWNERSHIP). It is a property of the
// message type (MessageType::ownership), so every endpoint of the type agrees: DDS only
// matches a reader and a writer of the same kind, and generic tools (gust_topic,
// gust_record, gust_replay) need no option to match.
enum class Ownership {
  kShared,     // every writer's samples are delivered
  kExclusive,  // only the owner's: the strongest writer (TopicSpec::ownership_strength)
               // that is alive and wrote within the type's ownership_deadline; see
               // LockstepBus for the rule at equal strengths
};
const char* to_string(Ownership o);

// What a bus needs to know of a message type, type-erased. The message library
// (gust/msgs/messages.hpp) defines one per IDL type; message_type<T>() finds it.
struct MessageType {
  const char* name;        // DDS type name, e.g. "gust::msg::Imu"
  QosClass default_qos;    // the class of the topics that carry it
  Ownership ownership;     // of every topic that carries it
  // kExclusive: a writer that has not written for this long loses ownership to the next
  // strongest one (DDS DEADLINE on readers and writers); 0 = no deadline.
  TimeNs ownership_deadline;
  void* (*create)();
  void (*destroy)(void*);
  void (*copy)(const void* from, void* to);
  // A new fastddsgen TopicDataType for this type (ownership passes to the caller).
  eprosima::fastdds::dds::TopicDataType* (*make_dds_type)();
  // YAML text of one sample; sequences longer than max_items are elided.
  std::string (*to_yaml)(const void* msg, int max_items);
  // Fill a default-constructed sample from YAML text (absent fields keep their
  // defaults); false with *error naming the offending key otherwise.
  bool (*from_yaml)(const std::string& yaml, void* msg, std::string* error);
};

template <class T>
const MessageType& message_type();  // specialised for every IDL type by gust/msgs

// Owns a heap sample of a type-erased message.
struct ErasedDeleter {
  const MessageType* type = nullptr;
  void operator()(void* p) const {
    if (p) type->destroy(p);
  }
};
using ErasedMessage = std::unique_ptr<void, ErasedDeleter>;
inline ErasedMessage make_erased(const MessageType& t) { return ErasedMessage(t.create(), ErasedDeleter{&t}); }

class ErasedPublisher {
 public:
  virtual ~ErasedPublisher() = default;
  virtual void publish(const void* msg) = 0;
  // Subscribers currently matched (DDS) or registered (lockstep).
  virtual int matched() const = 0;
  // Blocks until every matched reliable reader has acknowledged every sample written so
  // far, at most `timeout`; true when they all have (at once when none is matched).
  // For an app's shutdown (a final event that must arrive), never from a handler: it
  // blocks the executor. LockstepBus: always true (delivery is lossless).
  virtual bool wait_for_acknowledgments(TimeNs timeout) = 0;
};

template <class T>
class Publisher {
 public:
  Publisher() = default;
  explicit Publisher(std::unique_ptr<ErasedPublisher> impl) : impl_(std::move(impl)) {}
  void publish(const T& msg) { impl_->publish(&msg); }
  int matched() const { return impl_ ? impl_->matched() : 0; }
  // See ErasedPublisher::wait_for_acknowledgments.
  bool wait_for_acknowledgments(TimeNs timeout) { return impl_ ? impl_->wait_for_acknowledgments(timeout) : true; }
  explicit operator bool() const { return impl_ != nullptr; }

 private:
  std::unique_ptr<ErasedPublisher> impl_;
};

struct TopicSpec {
  std::string name;  // resolved, with the vehicle namespace
  const MessageType* type = nullptr;
  QosClass qos = QosClass::kSensor;
  // Writers of an exclusive type: DDS OWNERSHIP_STRENGTH (higher wins); ignored otherwise.
  int32_t ownership_strength = 0;
};

// What advertise() may change from the type's defaults.
struct AdvertiseOptions {
  std::optional<QosClass> qos;     // default: the type's class
  int32_t ownership_strength = 0;  // see TopicSpec
};

class Bus {
 public:
  using ErasedHandler = std::function<void(const void* msg)>;

  explicit Bus(std::string vehicle) : vehicle_(std::move(vehicle)) {}
  virtual ~Bus() = default;
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  template <class T>
  Publisher<T> advertise(const std::string& topic, std::optional<QosClass> qos = {}) {
    return Publisher<T>(advertise_untyped(spec<T>(topic, qos)));
  }
  template <class T>
  Publisher<T> advertise(const std::string& topic, const AdvertiseOptions& options) {
    TopicSpec s = spec<T>(topic, options.qos);
    s.ownership_strength = options.ownership_strength;
    return Publisher<T>(advertise_untyped(s));
  }

  // The handler runs on the executor thread; the sample is valid only during the call.
  template <class T>
  void subscribe(const std::string& topic, std::function<void(const T&)> handler,
                 std::optional<QosClass> qos = {}) {
    subscribe_untyped(spec<T>(topic, qos),
                      [h = std::move(handler)](const void* m) { h(*static_cast<const T*>(m)); });
  }

  // Periodic timer: first call at now() + period, then every period, on the executor.
  virtual void timer(TimeNs period, std::function<void()> handler) = 0;
  virtual TimeNs now() const = 0;

  // Type-erased forms, for generic tools (gust_topic, recorder, replay).
  virtual std::unique_ptr<ErasedPublisher> advertise_untyped(const TopicSpec& spec) = 0;
  virtual void subscribe_untyped(const TopicSpec& spec, ErasedHandler handler) = 0;

  const std::string& vehicle() const { return vehicle_; }
  // "imu" -> "<vehicle>/imu"; a leading '/' means absolute: "/clock" -> "clock".
  std::string resolve(const std::string& topic) const;

 private:
  template <class T>
  TopicSpec spec(const std::string& topic, std::optional<QosClass> qos) const {
    const MessageType& t = message_type<T>();
    return TopicSpec{resolve(topic), &t, qos.value_or(t.default_qos), 0};
  }

  std::string vehicle_;
};

}  // namespace gust
