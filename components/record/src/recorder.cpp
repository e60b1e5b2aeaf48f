#include "gust/record/recorder.hpp"

#include <fnmatch.h>

#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::record {

RecorderConfig RecorderConfig::load(const ConfigNode& root) {
  RecorderConfig c;
  c.include = root.get<std::vector<std::string>>("include", c.include);
  c.exclude = root.get<std::vector<std::string>>("exclude", c.exclude);
  c.flush_period_s = root.get<double>("flush_period_s", c.flush_period_s, in_range(0.01, 60.0));
  c.batch_messages =
      static_cast<size_t>(root.get<int>("batch_messages", static_cast<int>(c.batch_messages), in_range(1, 1000000)));
  if (c.include.empty()) root.fail("include", "must name at least one pattern (\"*\" records everything)");
  return c;
}

const char* qos_name(QosClass q) {
  switch (q) {
    case QosClass::kSensor: return "sensor";
    case QosClass::kLatched: return "latched";
    case QosClass::kCommand: return "command";
  }
  return "sensor";
}

std::optional<QosClass> qos_from_name(const std::string& name) {
  for (QosClass c : {QosClass::kSensor, QosClass::kLatched, QosClass::kCommand})
    if (name == qos_name(c)) return c;
  return std::nullopt;
}

bool topic_selected(const std::string& topic, const std::vector<std::string>& include,
                    const std::vector<std::string>& exclude) {
  const auto matches = [&](const std::vector<std::string>& patterns) {
    for (const auto& p : patterns)
      if (fnmatch(p.c_str(), topic.c_str(), 0) == 0) return true;
    return false;
  };
  return matches(include) && !matches(exclude);
}

Recorder::Recorder(Bus& bus, RecordingWriter& writer, const RecorderConfig& config) : bus_(bus), writer_(writer) {
  for (const auto& info : msgs::topic_catalog()) {
    if (!topic_selected(info.topic, config.include, config.exclude)) continue;
    auto s = std::make_unique<Stream>(Stream{info.topic, info.type, 0});
    s->id = writer_.add_topic(info.topic, info.type->name, qos_name(info.type->default_qos));
    const Stream* raw = s.get();
    bus_.subscribe_untyped(TopicSpec{bus_.resolve(info.topic), info.type, info.type->default_qos},
                           [this, raw](const void* m) { on_sample(*raw, m); });
    topics_.push_back(info.topic);
    streams_.push_back(std::move(s));
  }
  writer_.flush();
  bus_.timer(from_sec(config.flush_period_s), [this] { flush(); });
}

void Recorder::on_sample(const Stream& s, const void* msg) {
  if (failed_) return;
  int64_t stamp = 0;
  uint32_t seq = 0;
  const bool has_header = msgs::header_of(*s.type, msg, &stamp, &seq);
  if (!msgs::serialize_cdr(*s.type, msg, &buffer_)) {
    ++errors_;
    if (warn_limiter_.allow(bus_.now())) spdlog::warn("record: cannot serialize a sample of '{}'", s.name);
    return;
  }
  try {
    writer_.write(s.id, bus_.now(), stamp, seq, buffer_, has_header);
    ++recorded_;
  } catch (const BagError& e) {
    ++errors_;
    failed_ = true;
    spdlog::error("record: {}; recording stopped ({} samples kept)", e.what(), writer_.committed_count());
  }
}

void Recorder::flush() {
  if (failed_) return;
  try {
    writer_.flush();
  } catch (const BagError& e) {
    ++errors_;
    failed_ = true;
    spdlog::error("record: {}; recording stopped", e.what());
  }
}

}  // namespace gust::record
