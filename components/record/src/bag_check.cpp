#include "gust/record/bag_check.hpp"

#include <map>

#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::record {

PayloadCheckResult check_payloads(const RecordingReader& reader, const std::function<void(const UndecodableRow&)>& on_bad) {
  struct TopicDecoder {
    const BagTopic* topic = nullptr;
    const MessageType* type = nullptr;
    ErasedMessage sample{nullptr, ErasedDeleter{}};
    uint64_t index = 0;
  };
  std::map<int64_t, TopicDecoder> decoders;
  PayloadCheckResult result;
  BagMessage m;
  try {
    auto cursor = reader.read();
    while (cursor.next(&m)) {
      ++result.rows;
      auto [it, fresh] = decoders.try_emplace(m.topic_id);
      TopicDecoder& d = it->second;
      if (fresh) {
        d.topic = reader.topic_by_id(m.topic_id);
        d.type = d.topic ? msgs::find_message_type(d.topic->type_name) : nullptr;
        if (d.type) d.sample = make_erased(*d.type);
      }
      UndecodableRow bad;
      bad.row_id = m.row_id;
      bad.topic = d.topic ? d.topic->name : "topic id " + std::to_string(m.topic_id);
      bad.type_name = d.topic ? d.topic->type_name : "";
      bad.index = d.index++;
      bad.receive_ns = m.receive_ns;
      if (!d.topic) {
        bad.why = "topic id " + std::to_string(m.topic_id) + " is not in the topics table";
      } else if (!d.type) {
        bad.why = "type '" + d.topic->type_name + "' is unknown to this build";
      } else {
        bad.why = msgs::decode_problem(*d.type, m.data, d.sample.get());
      }
      if (bad.why.empty()) continue;
      ++result.undecodable;
      if (on_bad) on_bad(bad);
    }
  } catch (const BagError& e) {
    result.read_error = e.what();
  }
  return result;
}

}  // namespace gust::record
