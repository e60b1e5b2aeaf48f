// Payload check of a bag (gust_bag check): every message row is decoded with its topic's
// type, exactly as a replay would, and each row that does not decode is reported.
// The format's own integrity check (SQLite's, or MCAP's CRCs) only proves the file is
// sound storage; a recording of garbage payloads passes it. Either format.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "gust/record/recording.hpp"

namespace gust::record {

// One message row that a replay could not publish.
struct UndecodableRow {
  int64_t row_id = 0;     // bag: messages.id; MCAP: position in the file (BagMessage::row_id)
  std::string topic;      // recorded name, or "topic id N" when the topics table lacks it
  std::string type_name;  // the topic's type ("" when unknown)
  uint64_t index = 0;     // 0-based position among the rows of its topic, in receive order
  TimeNs receive_ns = 0;
  std::string why;        // what failed (msgs::decode_problem, unknown type, unknown topic)
};

struct PayloadCheckResult {
  uint64_t rows = 0;         // rows read
  uint64_t undecodable = 0;  // rows reported
  // Non-empty when reading stopped early on a corrupt file (BagError text, naming the
  // last row read); the rows before it were checked.
  std::string read_error;
  bool ok() const { return undecodable == 0 && read_error.empty(); }
};

// Reads every row in receive order and calls on_bad for each one that does not decode.
// Never throws for a corrupt file (read_error says why it stopped).
PayloadCheckResult check_payloads(const RecordingReader& reader, const std::function<void(const UndecodableRow&)>& on_bad);

}  // namespace gust::record
