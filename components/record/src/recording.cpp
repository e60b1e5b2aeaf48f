#include "gust/record/recording.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "gust/record/bag.hpp"
#include "gust/record/mcap.hpp"

namespace gust::record {

const char* format_name(RecordingFormat f) { return f == RecordingFormat::kMcap ? "mcap" : "gustbag"; }

RecordingFormat format_for_path(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".mcap" ? RecordingFormat::kMcap : RecordingFormat::kGustBag;
}

const BagTopic* RecordingReader::find_topic(const std::string& name) const {
  for (const auto& t : topics_)
    if (t.name == name) return &t;
  return nullptr;
}

const BagTopic* RecordingReader::topic_by_id(int64_t id) const {
  for (const auto& t : topics_)
    if (t.id == id) return &t;
  return nullptr;
}

std::string RecordingReader::metadata(const std::string& key, const std::string& fallback) const {
  auto it = metadata_.find(key);
  return it == metadata_.end() ? fallback : it->second;
}

std::unique_ptr<RecordingReader> open_recording(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw BagError(path + ": no such file");
  char head[16] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(head, sizeof(head));
  const auto got = static_cast<size_t>(in.gcount());
  const bool mcap = got >= kMcapMagic.size() && std::memcmp(head, kMcapMagic.data(), kMcapMagic.size()) == 0;
  const bool sqlite = got == sizeof(head) && std::memcmp(head, "SQLite format 3", 16) == 0;
  // A file named .mcap that is not SQLite gets the MCAP reader's diagnosis (bad magic...).
  if (mcap || (!sqlite && format_for_path(path) == RecordingFormat::kMcap)) return std::make_unique<McapReader>(path);
  return std::make_unique<BagReader>(path);
}

void RecordingWriter::set_gap_count(int64_t topic_id, uint64_t gaps) {
  auto it = topics_.find(topic_id);
  if (it == topics_.end()) throw BagError(path_ + ": gap count for unknown topic id " + std::to_string(topic_id));
  gap_count_ = gap_count_ - it->second.gaps + gaps;
  it->second.gaps = gaps;
}

void RecordingWriter::prepare_path(bool overwrite, const std::vector<std::string>& suffixes) {
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) return;
  if (!overwrite) throw BagError(path_ + ": file exists (refusing to overwrite a recording)");
  std::filesystem::remove(path_, ec);
  for (const auto& suffix : suffixes) std::filesystem::remove(path_ + suffix, ec);
}

RecordingWriter::TopicState& RecordingWriter::count_sample(int64_t topic_id, TimeNs receive_ns, uint32_t seq,
                                                           bool has_seq) {
  auto it = topics_.find(topic_id);
  if (it == topics_.end()) throw BagError(path_ + ": write to unknown topic id " + std::to_string(topic_id));
  TopicState& t = it->second;
  if (has_seq && t.seen && seq != t.last_seq + 1 && seq > t.last_seq) {
    const uint64_t missing = seq - t.last_seq - 1;
    t.gaps += missing;
    gap_count_ += missing;
  }
  if (has_seq) {
    t.seen = true;
    t.last_seq = seq;
  }
  ++t.count;
  ++message_count_;
  if (!start_ns_) start_ns_ = receive_ns;
  if (!end_ns_ || receive_ns > *end_ns_) end_ns_ = receive_ns;
  return t;
}

std::unique_ptr<RecordingWriter> create_recording(const std::string& path, RecordingFormat format,
                                                  const BagWriterOptions& options, bool overwrite,
                                                  const McapWriterOptions* mcap) {
  if (format == RecordingFormat::kMcap) return std::make_unique<McapWriter>(path, options, mcap ? *mcap : McapWriterOptions{}, overwrite);
  return std::make_unique<BagWriter>(path, options, overwrite);
}

ConvertResult convert_recording(const RecordingReader& in, const std::string& out_path, RecordingFormat format,
                                bool overwrite, const McapWriterOptions* mcap) {
  BagWriterOptions wo;
  wo.software_version = in.metadata("software_version", wo.software_version);
  wo.vehicle = in.metadata("vehicle", wo.vehicle);
  wo.start_ns = in.start_ns();
  const auto writer = create_recording(out_path, format, wo, overwrite, mcap);
  const BagInfo info = in.info();
  std::map<int64_t, int64_t> ids;  // input topic id -> output topic id
  for (const auto& t : info.topics) ids[t.id] = writer->add_topic(t.name, t.type_name, t.qos);
  auto cursor = in.read();
  BagMessage m;
  while (cursor.next(&m)) {
    auto it = ids.find(m.topic_id);
    if (it == ids.end())
      throw BagError(in.path() + ": message " + std::to_string(m.row_id) + " is on topic id " +
                     std::to_string(m.topic_id) + ", which the recording does not define");
    // Gaps are the source's (set below), not recounted: it knows which topics have a seq.
    writer->write(it->second, m.receive_ns, m.source_ns, m.seq, m.data, false);
  }
  for (const auto& t : info.topics) writer->set_gap_count(ids[t.id], t.gap_count);
  writer->close();
  return ConvertResult{writer->committed_count(), info.topics.size(), info.complete};
}

}  // namespace gust::record
