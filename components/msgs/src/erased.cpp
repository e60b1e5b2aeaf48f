// Operations on type-erased samples for generic tools: CDR bytes, header access, JSON
// and flat columns (recorder, replayer, gust_bag).
#include "gust/msgs/cdr.hpp"

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>

#include "gust/msgs/messages.hpp"

namespace gust::msgs {

namespace {

// One TopicDataType per message type, made on first use; serialize/deserialize are
// const-safe on it, the map itself is guarded.
eprosima::fastdds::dds::TopicDataType& dds_type(const MessageType& type) {
  static std::mutex mutex;
  static std::map<const MessageType*, std::unique_ptr<eprosima::fastdds::dds::TopicDataType>> types;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = types[&type];
  if (!slot) slot.reset(type.make_dds_type());
  return *slot;
}

using HeaderFn = bool (*)(const void*, int64_t*, uint32_t*);

template <class T>
bool typed_header(const void* m, int64_t* stamp, uint32_t* seq) {
  if constexpr (requires(const T& t) { t.header().stamp_ns(); }) {
    const auto& h = static_cast<const T*>(m)->header();
    *stamp = h.stamp_ns();
    *seq = h.seq();
    return true;
  } else {
    return false;
  }
}

}  // namespace

bool serialize_cdr(const MessageType& type, const void* msg, std::vector<uint8_t>* out) {
  auto& t = dds_type(type);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(t.getSerializedSizeProvider(const_cast<void*>(msg))());
  if (!t.serialize(const_cast<void*>(msg), &payload)) return false;
  out->assign(payload.data, payload.data + payload.length);
  return true;
}

std::string decode_problem(const MessageType& type, std::span<const uint8_t> bytes, void* msg) {
  if (bytes.size() < 4)
    return std::to_string(bytes.size()) + " bytes, less than the 4-byte CDR encapsulation header";
  // Plain CDR, big or little endian: 00 00 / 00 01 (the options bytes are free).
  if (bytes[0] != 0 || bytes[1] > 1) {
    char hex[16];
    std::snprintf(hex, sizeof(hex), "%02x %02x", bytes[0], bytes[1]);
    return std::string("encapsulation ") + hex + " is not plain CDR (00 00 or 00 01)";
  }
  auto& t = dds_type(type);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<uint32_t>(bytes.size());
  bool ok = false;
  try {
    // fastcdr throws NotEnoughMemoryException on truncated input, BadParamException on
    // impossible values (a bool byte other than 0 / 1, ...).
    ok = t.deserialize(&payload, msg);
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok) return std::string("truncated or corrupt CDR: does not decode as ") + type.name;
  // A sample re-serializes to exactly the bytes it came from (the recorder stores
  // serialize_cdr output), so extra bytes mean the data is not this sample.
  std::vector<uint8_t> again;
  if (!serialize_cdr(type, msg, &again)) return std::string("decodes as ") + type.name + " but does not re-encode";
  if (again.size() != bytes.size())
    return std::to_string(bytes.size()) + " bytes, but the " + type.name + " they decode to is " +
           std::to_string(again.size()) + " bytes (trailing data: garbage or another type)";
  return {};
}

bool deserialize_cdr(const MessageType& type, std::span<const uint8_t> bytes, void* msg) {
  return decode_problem(type, bytes, msg).empty();
}

bool header_of(const MessageType& type, const void* msg, int64_t* stamp_ns, uint32_t* seq) {
#define GUST_HEADER_OF(T) \
  if (&type == &message_type<msg::T>()) return typed_header<msg::T>(msg, stamp_ns, seq);
  GUST_MESSAGE_TYPES(GUST_HEADER_OF)
#undef GUST_HEADER_OF
  return false;
}

}  // namespace gust::msgs

#include "gust/msgs/flat.hpp"

namespace gust::msgs {

bool to_json(const MessageType& type, const void* msg, std::string* out) {
#define GUST_TO_JSON(T)                                  \
  if (&type == &message_type<msg::T>()) {                \
    *out = to_json(*static_cast<const msg::T*>(msg));    \
    return true;                                         \
  }
  GUST_MESSAGE_TYPES(GUST_TO_JSON)
#undef GUST_TO_JSON
  return false;
}

bool to_columns(const MessageType& type, const void* msg, std::vector<std::pair<std::string, std::string>>* out) {
#define GUST_TO_COLUMNS(T)                                  \
  if (&type == &message_type<msg::T>()) {                   \
    *out = to_columns(*static_cast<const msg::T*>(msg));    \
    return true;                                            \
  }
  GUST_MESSAGE_TYPES(GUST_TO_COLUMNS)
#undef GUST_TO_COLUMNS
  return false;
}

}  // namespace gust::msgs
