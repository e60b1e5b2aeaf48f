// gust_topic pub's path from YAML text to a published sample: MessageType::from_yaml
// (strict: unknown fields, wrong types and duplicate keys are errors naming the field),
// the header stamp it adds, then the CDR the bus writes, decoded back as a subscriber
// would. The contract is false with an error string; an exception is a finding.
#include "fuzz/entries.hpp"
#include "gust/core/bus.hpp"
#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::fuzz {

std::string run_topic_yaml(std::span<const uint8_t> bytes) {
  if (bytes.empty()) return "empty input";
  const auto& types = all_message_types();
  const MessageType& type = *types[bytes[0] % types.size()];
  const std::string text(reinterpret_cast<const char*>(bytes.data()) + 1, bytes.size() - 1);
  ErasedMessage msg = make_erased(type);
  std::string error;
  if (!type.from_yaml(text, msg.get(), &error)) return error.empty() ? "from_yaml failed without a reason" : error;
  std::string ignored;
  (void)type.from_yaml("{header: {stamp_ns: 1000000000}}", msg.get(), &ignored);
  std::vector<uint8_t> cdr;
  if (!msgs::serialize_cdr(type, msg.get(), &cdr)) return "does not serialize";
  ErasedMessage back = make_erased(type);
  // A sample the bus can write must decode at the subscriber.
  const std::string problem = msgs::decode_problem(type, cdr, back.get());
  if (!problem.empty()) __builtin_trap();
  return {};
}

int fuzz_topic_yaml(const uint8_t* data, size_t size) {
  (void)run_topic_yaml({data, size});
  return 0;
}

}  // namespace gust::fuzz
