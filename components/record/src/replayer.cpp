#include "gust/record/replayer.hpp"

#include <cmath>
#include <stdexcept>

#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/record/recorder.hpp"

namespace gust::record {

std::string ReplayOptions::validate() const {
  if (!(rate > 0.0) || !std::isfinite(rate)) return "rate must be > 0 (got " + std::to_string(rate) + ")";
  if (!(offset_s >= 0.0) || !std::isfinite(offset_s)) return "offset must be >= 0 s (got " + std::to_string(offset_s) + ")";
  if (include.empty()) return "include must name at least one pattern";
  return {};
}


std::string Replayer::failure() const {
  std::string out = error_;
  if (decode_errors_ > 0) {
    if (!out.empty()) out += "; ";
    out += std::to_string(decode_errors_) + " sample(s) did not decode and were skipped, the first: " +
           first_decode_error_;
  }
  return out;
}

Replayer::Replayer(Bus& bus, const RecordingReader& reader, const ReplayOptions& options)
    : bus_(bus), reader_(reader), options_(options) {
  if (const std::string e = options_.validate(); !e.empty()) throw std::invalid_argument("replay: " + e);
  // Topics with no samples in the file are not advertised (so a lockstep run can record
  // the components' outputs on them).
  for (const BagTopic& t : reader_.info().topics) {
    if (t.message_count == 0 || !topic_selected(t.name, options_.include, options_.exclude)) continue;
    const MessageType* type = msgs::find_message_type(t.type_name);
    if (!type)
      throw BagError(reader_.path() + ": topic '" + t.name + "' has type '" + t.type_name +
                     "', which this build does not know (exclude the topic to replay the rest)");
    auto it = options_.remap.find(t.name);
    const std::string name = it == options_.remap.end() ? t.name : it->second;
    Stream s{name, type, nullptr, make_erased(*type)};
    s.pub = bus_.advertise_untyped(TopicSpec{bus_.resolve(name), type, qos_from_name(t.qos).value_or(type->default_qos)});
    streams_.emplace(t.id, std::move(s));
  }
  if (streams_.empty()) throw BagError(reader_.path() + ": no recorded topic with samples matches the selection");
  bag_origin_ = reader_.start_ns() + from_sec(options_.offset_s);
  bus_origin_ = bus_.now();
  open_cursor();
}

std::vector<std::string> Replayer::topics() const {
  std::vector<std::string> out;
  for (const auto& [id, s] : streams_) out.push_back(s.name);
  return out;
}

void Replayer::open_cursor() {
  BagQuery q;
  for (const auto& [id, s] : streams_) q.topic_ids.push_back(id);
  q.from_receive_ns = bag_origin_;
  try {
    cursor_.emplace(reader_.read(q));
  } catch (const BagError& e) {
    error_ = e.what();
    pending_ = false;
    return;
  }
  advance();
}

void Replayer::advance() {
  pending_ = false;
  try {
    pending_ = cursor_ && cursor_->next(&next_);
  } catch (const BagError& e) {
    error_ = e.what();
    spdlog::error("replay: {}", error_);
    return;
  }
  if (pending_) {
    last_receive_ = std::max(last_receive_, next_.receive_ns);
    return;
  }
  if (options_.loop && published_ > 0) {
    // The next pass starts one nominal step after the last sample of this one.
    loop_shift_ += last_receive_ - bag_origin_ + kNsPerMs;
    ++loops_;
    last_receive_ = 0;
    cursor_.reset();
    open_cursor();
  }
}

TimeNs Replayer::due(TimeNs receive_ns) const {
  const double bag_dt = static_cast<double>(receive_ns - bag_origin_ + loop_shift_);
  return bus_origin_ + static_cast<TimeNs>(std::llround(bag_dt / options_.rate));
}

std::optional<TimeNs> Replayer::next_due() const {
  if (!pending_) return std::nullopt;
  return due(next_.receive_ns);
}

size_t Replayer::publish_due(TimeNs now) {
  size_t n = 0;
  while (pending_ && due(next_.receive_ns) <= now) {
    Stream& s = streams_.at(next_.topic_id);
    const std::string why = msgs::decode_problem(*s.type, next_.data, s.sample.get());
    if (why.empty()) {
      s.pub->publish(s.sample.get());
      ++published_;
      ++n;
    } else {
      ++decode_errors_;
      const BagTopic* t = reader_.topic_by_id(next_.topic_id);
      const std::string what = reader_.path() + ": row " + std::to_string(next_.row_id) + " (topic '" +
                               (t ? t->name : s.name) + "', receive_ns " + std::to_string(next_.receive_ns) +
                               "): " + why;
      if (first_decode_error_.empty()) first_decode_error_ = what;
      if (warn_limiter_.allow(now)) spdlog::warn("replay: skipped {} ({} so far)", what, decode_errors_);
    }
    advance();
  }
  return n;
}

void Replayer::run_on_timer(TimeNs period) {
  bus_.timer(period, [this] { publish_due(bus_.now()); });
}

void Replayer::schedule_exact(LockstepBus& bus) {
  const auto t = next_due();
  if (!t) return;
  bus.schedule_at(std::max(*t, bus.now()), [this, &bus] {
    publish_due(bus.now());
    schedule_exact(bus);
  });
}

}  // namespace gust::record
