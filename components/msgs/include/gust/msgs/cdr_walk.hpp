// A bounds check of CDR bytes before fastcdr decodes them. fastcdr (1.0, Fast DDS 2.9)
// resizes a sequence of structs to the count read from the stream after checking only
// that that many BYTES remain, and every fastddsgen struct constructor re-registers the
// type objects of its IDL file (dozens of map lookups): a 7 KB corridor claiming 7000
// halfspaces took 0.5 s of CPU to refuse, so a hostile 1 MB sample stalls a subscriber for
// seconds (found by fuzz/fuzz_cdr). The walk follows T's field list (reflect.hpp, IDL order)
// through the bytes with plain CDR alignment, allocating nothing, and accepts only when
// every field, string and sequence lies inside them; then fastcdr never constructs more
// elements than the bytes hold. O(bytes) per sample.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "gust/msgs/reflect.hpp"

namespace gust::msgs {

namespace cdr_walk_detail {

struct Cursor {
  const uint8_t* data = nullptr;  // after the 4-byte encapsulation header (alignment origin)
  size_t size = 0;
  size_t pos = 0;
  bool little_endian = true;
  std::vector<const char*> fields;  // the field path being walked
  std::string problem;

  bool fail(const std::string& what) {
    std::string path;
    for (const char* f : fields) path += (path.empty() ? "" : ".") + std::string(f);
    problem = what + " at byte " + std::to_string(pos + 4) + " (field '" + path + "')";
    return false;
  }
  bool align(size_t a) {
    const size_t p = (pos + a - 1) / a * a;
    if (p > size) return fail("data ends");
    pos = p;
    return true;
  }
  bool skip(uint64_t n) {
    if (n > size - pos) return fail("data ends");
    pos += static_cast<size_t>(n);
    return true;
  }
  bool read_u32(uint32_t* v) {
    if (!align(4) || 4 > size - pos) return fail("data ends");
    const uint8_t* b = data + pos;
    *v = little_endian ? (uint32_t{b[0]} | uint32_t{b[1]} << 8 | uint32_t{b[2]} << 16 | uint32_t{b[3]} << 24)
                       : (uint32_t{b[3]} | uint32_t{b[2]} << 8 | uint32_t{b[1]} << 16 | uint32_t{b[0]} << 24);
    pos += 4;
    return true;
  }
};

// Wire size of a primitive (enums are 32-bit in CDR).
template <class T>
constexpr size_t primitive_size() {
  if constexpr (std::is_enum_v<T>) {
    return 4;
  } else {
    return sizeof(T);
  }
}

template <class T>
bool walk(Cursor& c);

template <class E>
bool walk_elements(Cursor& c, uint64_t count) {
  if constexpr (std::is_arithmetic_v<E> || std::is_enum_v<E>) {
    if (count == 0) return true;
    constexpr size_t n = primitive_size<E>();
    return c.align(n) && c.skip(count * n);
  } else {
    // Every element takes at least one byte: a count beyond the bytes left is refused
    // before any element is walked.
    if (count > c.size - c.pos) return c.fail("sequence of " + std::to_string(count) + " elements");
    for (uint64_t i = 0; i < count; ++i)
      if (!walk<E>(c)) return false;
    return true;
  }
}

template <class T>
bool walk(Cursor& c) {
  if constexpr (std::is_same_v<T, std::string>) {
    uint32_t length = 0;
    return c.read_u32(&length) && c.skip(length);
  } else if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
    constexpr size_t n = primitive_size<T>();
    return c.align(n) && c.skip(n);
  } else if constexpr (is_vector<T>::value) {
    uint32_t count = 0;
    return c.read_u32(&count) && walk_elements<typename T::value_type>(c, count);
  } else if constexpr (is_std_array<T>::value) {
    return walk_elements<typename T::value_type>(c, std::tuple_size_v<T>);
  } else {
    static const T shape{};  // only its field types are used
    bool ok = true;
    for_each_field(shape, [&](const char* name, const auto& f) {
      if (!ok) return;
      c.fields.push_back(name);
      ok = walk<std::decay_t<decltype(f)>>(c);
      if (ok) c.fields.pop_back();  // on failure the path stays for the message
    });
    return ok;
  }
}

}  // namespace cdr_walk_detail

// "" when `bytes` (encapsulation header first, plain CDR of either endianness) hold every
// field of one T, each string and sequence inside the bytes; else what does not fit and
// where ("sequence of 7000 elements at byte 52 (field 'polytopes.halfspaces')").
// Trailing bytes are not judged here (decode_problem does).
template <class T>
std::string cdr_layout_problem(std::span<const uint8_t> bytes) {
  if (bytes.size() < 4) return "shorter than the 4-byte encapsulation header";
  cdr_walk_detail::Cursor c;
  c.data = bytes.data() + 4;
  c.size = bytes.size() - 4;
  c.little_endian = bytes[1] == 1;
  if (!cdr_walk_detail::walk<T>(c)) return c.problem;
  return {};
}

}  // namespace gust::msgs
