// CDR bytes of type-erased samples, exactly as Fast DDS puts them on the wire (the 4-byte
// encapsulation header first). The recorder stores these; the replayer turns them back
// into samples.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "gust/core/bus.hpp"

namespace gust::msgs {

// False only if the type's serializer fails (it does not for Gust types).
bool serialize_cdr(const MessageType& type, const void* msg, std::vector<uint8_t>* out);
// False for bytes that are not exactly one sample of `type` (decode_problem says why).
bool deserialize_cdr(const MessageType& type, std::span<const uint8_t> bytes, void* msg);
// Decodes `bytes` into *msg; empty when they are exactly one sample of `type`, else why
// not: shorter than the encapsulation header, an encapsulation other than plain CDR,
// truncated or corrupt data, or bytes left over after the sample (garbage, or another
// type whose start happens to decode). Bytes of another type with exactly the same
// layout (e.g. a Goal read as an Imu: both 72 bytes of header and doubles) do decode:
// CDR carries no type information.
std::string decode_problem(const MessageType& type, std::span<const uint8_t> bytes, void* msg);

// The Header of a sample whose type has one (every topic type); false otherwise.
bool header_of(const MessageType& type, const void* msg, int64_t* stamp_ns, uint32_t* seq);

}  // namespace gust::msgs
