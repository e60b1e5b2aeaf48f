// CDR deserialisation of every IDL type, then what the project does with a decoded sample:
// the generic tools' conversions (YAML, JSON, flat columns, header) and the plausibility
// checks the components apply (gust/msgs/validate.hpp).
#include "fuzz/entries.hpp"

#include "gust/msgs/cdr.hpp"
#include "gust/msgs/flat.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/msgs/validate.hpp"

namespace gust::fuzz {

namespace {

// The checks consumers apply to the sample (frontend, corridor, NMPC, tools).
std::string validate(const MessageType& type, const void* m) {
  if (&type == &message_type<msg::Odometry>()) return msgs::check_odometry(*static_cast<const msg::Odometry*>(m));
  if (&type == &message_type<msg::ExternalForce>()) {
    const auto& f = *static_cast<const msg::ExternalForce*>(m);
    msgs::ForceGate gate{msgs::ForceGateOptions{}};
    const std::string first = gate.check(f);
    gate.check(f);  // the same estimate again: no jump
    return first.empty() ? msgs::check_external_force(f, msgs::envelope_from_thrust(2.0 * 9.81)) : first;
  }
  if (&type == &message_type<msg::Goal>()) return msgs::check_goal(*static_cast<const msg::Goal*>(m));
  if (&type == &message_type<msg::ReferencePath>())
    return msgs::check_reference_path(*static_cast<const msg::ReferencePath*>(m));
  if (&type == &message_type<msg::Corridor>()) return msgs::check_corridor(*static_cast<const msg::Corridor*>(m), 32);
  return {};
}

}  // namespace

std::string run_cdr(std::span<const uint8_t> bytes) {
  if (bytes.empty()) return "empty input";
  const auto& types = all_message_types();
  const MessageType& type = *types[bytes[0] % types.size()];
  ErasedMessage msg = make_erased(type);
  const std::string problem = msgs::decode_problem(type, bytes.subspan(1), msg.get());
  if (!problem.empty()) return problem;
  // What gust_topic echo, gust_bag export and the recorder do with a decoded sample.
  (void)type.to_yaml(msg.get(), 16);
  std::string json;
  msgs::to_json(type, msg.get(), &json);
  std::vector<std::pair<std::string, std::string>> columns;
  msgs::to_columns(type, msg.get(), &columns);
  int64_t stamp = 0;
  uint32_t seq = 0;
  msgs::header_of(type, msg.get(), &stamp, &seq);
  return validate(type, msg.get());
}

int fuzz_cdr(const uint8_t* data, size_t size) {
  (void)run_cdr({data, size});
  return 0;
}

}  // namespace gust::fuzz
