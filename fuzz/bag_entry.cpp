// The recording readers (SQLite .gustbag and MCAP) on a whole file: the bytes are written
// to a temp file that is opened as gust_bag and gust_replay open it (open_recording picks
// the format by content), then everything is read: info, metadata, every message,
// the format's integrity check and the payload check of gust_bag check. The contract is
// BagError naming the file and the cause; anything else is a finding.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fuzz/entries.hpp"
#include "gust/record/bag_check.hpp"
#include "gust/record/recording.hpp"

namespace gust::fuzz {

namespace {

// One folder per process (ctest and libFuzzer workers may run side by side); emptied
// after every input so SQLite's -wal / -shm files never carry over.
const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("gust_fuzz_bag_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(scratch_dir(), ec)) std::filesystem::remove(e.path(), ec);
  }
};

std::string read_all(const std::string& path) {
  const auto reader = record::open_recording(path);
  (void)reader->format();
  (void)reader->topics();
  (void)reader->metadata("vehicle");
  (void)reader->start_ns();
  const record::BagInfo info = reader->info();
  (void)info.duration_s();
  record::BagQuery all;
  auto cursor = reader->read(all);
  record::BagMessage m;
  uint64_t n = 0;
  while (cursor.next(&m)) {
    (void)reader->topic_by_id(m.topic_id);
    ++n;
  }
  // A query by topic and time, as gust_bag export --topic / --from does.
  if (!reader->topics().empty()) {
    record::BagQuery some;
    some.topic_ids.push_back(reader->topics().front().id);
    some.from_receive_ns = info.first_receive_ns;
    some.to_receive_ns = info.first_receive_ns + (info.last_receive_ns - info.first_receive_ns) / 2;
    auto c = reader->read(some);
    while (c.next(&m)) {
    }
  }
  const std::string integrity = reader->check_integrity();
  const record::PayloadCheckResult payloads = record::check_payloads(*reader, [](const record::UndecodableRow&) {});
  if (!integrity.empty()) return "integrity: " + integrity;
  if (!payloads.read_error.empty()) return payloads.read_error;
  if (payloads.undecodable > 0) return std::to_string(payloads.undecodable) + " undecodable rows";
  // A killed recorder's file reads up to where it ends; it is reported, not an error.
  if (!info.complete) return "incomplete: " + (info.incomplete_reason.empty() ? "not closed" : info.incomplete_reason);
  return {};
}

}  // namespace

std::string run_bag(std::span<const uint8_t> bytes) {
  ScratchCleanup cleanup;
  const std::string path = (scratch_dir() / "input.bag").string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  try {
    return read_all(path);
  } catch (const record::BagError& e) {
    return e.what();
  }
}

int fuzz_bag(const uint8_t* data, size_t size) {
  (void)run_bag({data, size});
  return 0;
}

}  // namespace gust::fuzz
