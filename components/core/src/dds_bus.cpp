#include "gust/core/dds_bus.hpp"

#include <chrono>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace gust {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

TimeNs wall_clock_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace {

TimeNs steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Reliability, durability and history of each class. Memory mode allows samples
// larger than the preallocated size (clouds and maps are unbounded sequences).
template <class Qos>
void apply_class(QosClass c, Qos* q) {
  switch (c) {
    case QosClass::kSensor:
      q->reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
      q->durability().kind = dds::VOLATILE_DURABILITY_QOS;
      q->history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q->history().depth = 10;
      break;
    case QosClass::kLatched:
      q->reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q->durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      q->history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q->history().depth = 1;
      break;
    case QosClass::kCommand:
      q->reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
      q->durability().kind = dds::VOLATILE_DURABILITY_QOS;
      q->history().kind = dds::KEEP_LAST_HISTORY_QOS;
      q->history().depth = 10;
      break;
  }
  q->endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

// Exclusive ownership of the type (Bus: Ownership): the kind on every endpoint (DDS only
// matches readers and writers of one kind), the strength on writers, the deadline on both
// (a writer offers what the reader requests, so they match).
template <class Qos>
void apply_ownership(const MessageType& type, Qos* q) {
  if (type.ownership != Ownership::kExclusive) return;
  q->ownership().kind = dds::EXCLUSIVE_OWNERSHIP_QOS;
  if (type.ownership_deadline > 0)
    q->deadline().period = eprosima::fastrtps::Duration_t(static_cast<int32_t>(type.ownership_deadline / kNsPerSec),
                                                          static_cast<uint32_t>(type.ownership_deadline % kNsPerSec));
}

// Collects the Fast DDS errors logged while a secure participant is created: Fast DDS
// only logs why it refused a keystore and returns a null participant.
class SecurityErrorCollector final : public dds::LogConsumer {
 public:
  static SecurityErrorCollector& instance() {
    static SecurityErrorCollector* collector = [] {
      auto owned = std::make_unique<SecurityErrorCollector>();
      SecurityErrorCollector* raw = owned.get();
      dds::Log::RegisterConsumer(std::move(owned));  // Fast DDS owns it until exit
      return raw;
    }();
    return *collector;
  }
  void Consume(const dds::Log::Entry& e) override {
    if (e.kind != dds::Log::Kind::Error) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (collecting_ && errors_.size() < 8) errors_.push_back(e.message);
  }
  void start() {
    std::lock_guard<std::mutex> lock(mutex_);
    errors_.clear();
    collecting_ = true;
  }
  std::vector<std::string> stop() {
    dds::Log::Flush();
    std::lock_guard<std::mutex> lock(mutex_);
    collecting_ = false;
    return std::move(errors_);
  }

 private:
  std::mutex mutex_;
  bool collecting_ = false;
  std::vector<std::string> errors_;
};

// The builtin plugins' properties on the participant QoS (Fast DDS 2.9 names).
// ROS_DISCOVERY_SERVER turns a participant with simple discovery into a client of the
// servers it lists; a super client of the same servers learns every endpoint, not only
// those matching its own.
void use_discovery_server_as_super_client(dds::DomainParticipantQos* pq) {
  namespace rtps = eprosima::fastrtps::rtps;
  auto& discovery = pq->wire_protocol().builtin.discovery_config;
  const std::string& servers = eprosima::fastdds::rtps::ros_discovery_server_env();
  if (servers.empty() || discovery.discoveryProtocol != rtps::DiscoveryProtocol_t::SIMPLE) return;
  rtps::RemoteServerList_t list;
  if (!eprosima::fastdds::rtps::load_environment_server_info(servers, list) || list.empty())
    throw std::runtime_error("ROS_DISCOVERY_SERVER='" + servers +
                             "' is not a list of discovery servers (address:port, ';' between servers)");
  discovery.discoveryProtocol = rtps::DiscoveryProtocol_t::SUPER_CLIENT;
  discovery.m_DiscoveryServers = list;
}

void add_security_properties(const DdsBusOptions& o, dds::DomainParticipantQos* pq) {
  const KeystoreFiles f = keystore_files(o.security_dir, o.security_identity);
  const auto uri = [](const std::string& file) { return "file://" + std::filesystem::absolute(file).string(); };
  auto& props = pq->properties().properties();
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.ca));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key));
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.ca));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions));
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

struct DdsBus::Impl : public dds::DomainParticipantListener {
  struct Reader : public dds::DataReaderListener {
    Impl* impl = nullptr;
    const MessageType* type = nullptr;
    ErasedHandler handler;
    dds::DataReader* reader = nullptr;

    void on_data_available(dds::DataReader* r) override {
      dds::SampleInfo info;
      for (;;) {
        ErasedMessage m = make_erased(*type);
        if (r->take_next_sample(m.get(), &info) != ReturnCode_t::RETCODE_OK) break;
        if (!info.valid_data) continue;
        std::shared_ptr<void> sample(m.release(), ErasedDeleter{type});
        impl->enqueue([this, sample] { handler(sample.get()); });
      }
    }
  };

  class Writer final : public ErasedPublisher {
   public:
    explicit Writer(dds::DataWriter* w) : writer_(w) {}
    void publish(const void* msg) override { writer_->write(const_cast<void*>(msg)); }
    int matched() const override {
      dds::PublicationMatchedStatus s;
      writer_->get_publication_matched_status(s);
      return s.current_count;
    }
    bool wait_for_acknowledgments(TimeNs timeout) override {
      const TimeNs t = std::max<TimeNs>(timeout, 0);
      const eprosima::fastrtps::Duration_t max_wait(static_cast<int32_t>(t / kNsPerSec),
                                                    static_cast<uint32_t>(t % kNsPerSec));
      return writer_->wait_for_acknowledgments(max_wait) == ReturnCode_t::RETCODE_OK;
    }

   private:
    dds::DataWriter* writer_;
  };

  struct TimerEntry {
    TimeNs next_due;
    TimeNs period;
    std::function<void()> handler;
  };

  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::map<std::string, dds::Topic*> topics;
  std::map<std::string, dds::TypeSupport> types;
  std::vector<std::unique_ptr<Reader>> readers;
  std::deque<TimerEntry> timers;  // deque: a handler may add timers without moving itself
  dds::DataWriterQos writer_base;
  dds::DataReaderQos reader_base;

  std::mutex mutex;
  std::condition_variable cv;
  std::deque<std::function<void()>> queue;
  std::atomic<bool> stop_requested{false};

  mutable std::mutex discovery_mutex;
  std::map<std::string, DiscoveredTopic> discovered;

  void enqueue(std::function<void()> f) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      queue.push_back(std::move(f));
    }
    cv.notify_one();
  }

  void note(const std::string& topic, const std::string& type, int dw, int dr) {
    std::lock_guard<std::mutex> lock(discovery_mutex);
    DiscoveredTopic& d = discovered[topic];
    d.name = topic;
    d.type = type;
    d.writers = std::max(0, d.writers + dw);
    d.readers = std::max(0, d.readers + dr);
  }

  void on_publisher_discovery(dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    const int d = info.status == S::DISCOVERED_WRITER ? 1 : info.status == S::REMOVED_WRITER ? -1 : 0;
    note(info.info.topicName().to_string(), info.info.typeName().to_string(), d, 0);
  }
  void on_subscriber_discovery(dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS;
    const int d = info.status == S::DISCOVERED_READER ? 1 : info.status == S::REMOVED_READER ? -1 : 0;
    note(info.info.topicName().to_string(), info.info.typeName().to_string(), 0, d);
  }

  WireNaming wire = WireNaming::kGust;

  dds::Topic* topic_for(const TopicSpec& spec) {
    const std::string tname = wire_type_name(spec.type->name, wire);
    if (!types.count(tname)) {
      dds::TypeSupport ts(spec.type->make_dds_type());
      // Do not announce TypeObjects in discovery: Fast DDS 2.9 fails to build a dynamic
      // type from one with a sequence of structs (ReferencePath, Corridor: "unsupported
      // type kind: 242"), and after that failure the participant stops delivering data.
      // Peers match on type names, which every Gust process shares.
      ts->auto_fill_type_object(false);
      ts->auto_fill_type_information(false);
      if (ts.register_type(participant, tname) != ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("DdsBus: cannot register type " + tname);
      types.emplace(tname, ts);
    }
    auto it = topics.find(spec.name);
    if (it != topics.end()) {
      if (it->second->get_type_name() != tname)
        throw std::logic_error("DdsBus: topic '" + spec.name + "' used with type " + tname +
                               " but it carries " + it->second->get_type_name());
      return it->second;
    }
    dds::TopicQos tq = dds::TOPIC_QOS_DEFAULT;
    apply_ownership(*spec.type, &tq);
    const std::string wire_name = wire_topic_name(spec.name, spec.type->name, wire);
    dds::Topic* t = participant->create_topic(wire_name, tname, tq);
    if (!t) throw std::runtime_error("DdsBus: cannot create topic '" + wire_name + "'");
    topics.emplace(spec.name, t);
    return t;
  }
};

DdsBus::DdsBus(const DdsBusOptions& options)
    : Bus(options.vehicle), options_(options), impl_(std::make_unique<Impl>()) {
  impl_->wire = options.wire;
  if (options.domain_id < 0 || options.domain_id > 232)
    throw std::runtime_error("DDS domain id " + std::to_string(options.domain_id) +
                             " is out of range: allowed 0..232");
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (!options.profile_file.empty()) {
    if (!std::ifstream(options.profile_file))
      throw std::runtime_error("DDS profile file '" + options.profile_file + "' cannot be opened");
    if (factory->load_XML_profiles_file(options.profile_file) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS profile file '" + options.profile_file +
                               "' is not a valid Fast DDS XML profiles file");
  } else {
    // Reads FASTRTPS_DEFAULT_PROFILES_FILE (and DEFAULT_FASTRTPS_PROFILES.xml) if set.
    if (factory->load_profiles() != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS profiles from FASTRTPS_DEFAULT_PROFILES_FILE could not be loaded");
  }
  dds::DomainParticipantQos pq;
  if (factory->get_participant_qos_from_profile("gust_participant", pq) != ReturnCode_t::RETCODE_OK)
    factory->get_default_participant_qos(pq);
  pq.name(options.participant_name);
  if (options.discover_all_endpoints) use_discovery_server_as_super_client(&pq);
  const bool secure = !options.security_dir.empty();
  if (secure) {
    if (options.security_identity.empty())
      throw SecurityError("DDS-Security: no identity given for the keystore " + options.security_dir);
    check_keystore(options.security_dir, options.security_identity);
    add_security_properties(options, &pq);
    SecurityErrorCollector::instance().start();
  }
  impl_->participant = factory->create_participant(options.domain_id, pq, impl_.get(),
                                                   dds::StatusMask::none());
  if (secure) {
    const auto errors = SecurityErrorCollector::instance().stop();
    if (!impl_->participant) {
      std::string why;
      for (const auto& e : errors) why += (why.empty() ? "" : "; ") + e;
      throw SecurityError("DDS-Security refused the keystore of identity '" + options.security_identity +
                          "' in " + options.security_dir + " (a tampered or foreign-signed permissions or " +
                          "governance file, an expired certificate or a key not of the certificate): " +
                          (why.empty() ? "Fast DDS gave no reason" : why));
    }
  }
  if (!impl_->participant)
    throw std::runtime_error("DDS participant creation failed on domain " +
                             std::to_string(options.domain_id) + " (see Fast DDS log above)");
  impl_->publisher = impl_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!impl_->publisher || !impl_->subscriber)
    throw std::runtime_error("DDS publisher/subscriber creation failed");
  if (impl_->publisher->get_datawriter_qos_from_profile("gust_writer", impl_->writer_base) !=
      ReturnCode_t::RETCODE_OK)
    impl_->writer_base = dds::DATAWRITER_QOS_DEFAULT;
  if (impl_->subscriber->get_datareader_qos_from_profile("gust_reader", impl_->reader_base) !=
      ReturnCode_t::RETCODE_OK)
    impl_->reader_base = dds::DATAREADER_QOS_DEFAULT;
}

DdsBus::~DdsBus() {
  if (impl_->participant) {
    // Readers go first so no listener runs while the rest is torn down.
    impl_->participant->set_listener(nullptr);
    impl_->participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->queue.clear();
}

TimeNs DdsBus::now() const { return wall_clock_ns(); }

void DdsBus::timer(TimeNs period, std::function<void()> handler) {
  if (period <= 0) throw std::invalid_argument("DdsBus::timer: period must be > 0");
  impl_->timers.push_back(Impl::TimerEntry{steady_ns() + period, period, std::move(handler)});
}

std::string DdsBus::wire_topic(const std::string& resolved_topic, const MessageType& type) const {
  return wire_topic_name(resolved_topic, type.name, options_.wire);
}

std::string DdsBus::denied_by_permissions(const std::string& action) const {
  return " (DDS-Security is on: the usual cause is that identity '" + options_.security_identity +
         "' is not permitted to " + action + " it, see " +
         (std::filesystem::path(options_.security_dir) / options_.security_identity / "permissions.xml").string() + ")";
}

std::unique_ptr<ErasedPublisher> DdsBus::advertise_untyped(const TopicSpec& spec) {
  dds::Topic* t = impl_->topic_for(spec);
  dds::DataWriterQos q = impl_->writer_base;
  apply_class(spec.qos, &q);
  apply_ownership(*spec.type, &q);
  if (spec.type->ownership == Ownership::kExclusive)
    q.ownership_strength().value = static_cast<uint32_t>(std::max<int32_t>(spec.ownership_strength, 0));
  dds::DataWriter* w = impl_->publisher->create_datawriter(t, q);
  if (!w && !options_.security_dir.empty())
    throw SecurityError("DdsBus: cannot create writer on '" + spec.name + "'" + denied_by_permissions("publish"));
  if (!w) throw std::runtime_error("DdsBus: cannot create writer on '" + spec.name + "'");
  return std::make_unique<Impl::Writer>(w);
}

void DdsBus::subscribe_untyped(const TopicSpec& spec, ErasedHandler handler) {
  dds::Topic* t = impl_->topic_for(spec);
  auto r = std::make_unique<Impl::Reader>();
  r->impl = impl_.get();
  r->type = spec.type;
  r->handler = std::move(handler);
  dds::DataReaderQos q = impl_->reader_base;
  apply_class(spec.qos, &q);
  apply_ownership(*spec.type, &q);
  r->reader = impl_->subscriber->create_datareader(t, q, r.get(), dds::StatusMask::data_available());
  if (!r->reader && !options_.security_dir.empty())
    throw SecurityError("DdsBus: cannot create reader on '" + spec.name + "'" + denied_by_permissions("subscribe to"));
  if (!r->reader) throw std::runtime_error("DdsBus: cannot create reader on '" + spec.name + "'");
  impl_->readers.push_back(std::move(r));
}

int DdsBus::spin_once(TimeNs max_wait) {
  Impl& m = *impl_;
  TimeNs deadline = steady_ns() + max_wait;
  for (const auto& t : m.timers) deadline = std::min(deadline, t.next_due);
  std::deque<std::function<void()>> ready;
  {
    std::unique_lock<std::mutex> lock(m.mutex);
    const TimeNs wait = deadline - steady_ns();
    if (m.queue.empty() && wait > 0 && !m.stop_requested)
      m.cv.wait_for(lock, std::chrono::nanoseconds(wait),
                    [&] { return !m.queue.empty() || m.stop_requested.load(); });
    ready.swap(m.queue);
  }
  int n = 0;
  for (auto& f : ready) {
    f();
    ++n;
  }
  const TimeNs now = steady_ns();
  for (size_t i = 0; i < m.timers.size(); ++i) {  // index: handlers may add timers
    if (m.timers[i].next_due > now) continue;
    // Keep the phase; skip ticks missed while the executor was busy.
    const TimeNs period = m.timers[i].period;
    m.timers[i].next_due += period * (1 + (now - m.timers[i].next_due) / period);
    m.timers[i].handler();
    ++n;
  }
  return n;
}

void DdsBus::spin(const std::atomic<bool>* external_stop) {
  while (!impl_->stop_requested && !(external_stop && external_stop->load()))
    spin_once(50 * kNsPerMs);
}

void DdsBus::stop() {
  impl_->stop_requested = true;
  impl_->cv.notify_all();
}

std::vector<DiscoveredTopic> DdsBus::discovered_topics() const {
  std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
  std::vector<DiscoveredTopic> out;
  for (const auto& kv : impl_->discovered) out.push_back(kv.second);
  return out;
}

}  // namespace gust
