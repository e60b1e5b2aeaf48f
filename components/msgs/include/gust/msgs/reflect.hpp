// Compile-time field lists of the IDL types, so generic code (YAML echo and publish,
// CSV/JSON export, random fill in tests) works on every message without per-type code.
// The lists are checked against fastddsgen's TypeObject in tests/msgs, so a field added
// to the IDL and not here fails the build's tests.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

namespace gust::msgs {

template <class Get>
struct Field {
  const char* name;
  Get get;  // get(msg) -> field (a reference when msg is non-const)
};
template <class Get>
Field(const char*, Get) -> Field<Get>;

// Specialised per IDL struct: static auto fields() -> std::tuple<Field<...>...>;
// static constexpr const char* name.
template <class T>
struct Reflect;

// Specialised per IDL enum: static constexpr std::array<const char*, N> names.
template <class E>
struct EnumNames;

#define GUST_FIELD(member) \
  ::gust::msgs::Field { #member, [](auto& m) -> decltype(auto) { return m.member(); } }

#define GUST_REFLECT(Type, ...)                                          \
  template <>                                                            \
  struct Reflect<Type> {                                                 \
    static constexpr const char* name = #Type;                           \
    static auto fields() { return std::make_tuple(__VA_ARGS__); }        \
  }

template <class T, class = void>
struct is_reflected : std::false_type {};
template <class T>
struct is_reflected<T, std::void_t<decltype(Reflect<T>::fields())>> : std::true_type {};

template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};

template <class T>
struct is_std_array : std::false_type {};
template <class T, size_t N>
struct is_std_array<std::array<T, N>> : std::true_type {};

template <class T>
constexpr bool is_scalar_v = std::is_arithmetic_v<T> || std::is_enum_v<T> || std::is_same_v<T, std::string>;

// Calls f(name, field_ref) for every field of msg, in IDL order.
template <class T, class F>
void for_each_field(T& msg, F&& f) {
  using Base = std::remove_const_t<T>;
  std::apply([&](auto&&... field) { (f(field.name, field.get(msg)), ...); }, Reflect<Base>::fields());
}

template <class T>
constexpr size_t field_count() {
  return std::tuple_size_v<decltype(Reflect<T>::fields())>;
}

template <class E>
const char* enum_name(E v) {
  const auto& names = EnumNames<E>::names;
  const auto i = static_cast<size_t>(v);
  return i < names.size() ? names[i] : "?";
}

}  // namespace gust::msgs
