// Random samples of any reflected message type (gust/msgs/reflect.hpp field lists), for
// round-trip tests: every field, nested structs, sequences (0-5 elements) and arrays.
#pragma once

#include <random>
#include <string>
#include <type_traits>

#include "gust/msgs/fields.hpp"

namespace gust::testing {

template <class T>
void fill(T* v, std::mt19937_64& rng);

template <class T>
void fill_value(T* v, std::mt19937_64& rng) {
  using msgs::EnumNames;
  if constexpr (std::is_same_v<T, bool>) {
    *v = rng() & 1;
  } else if constexpr (std::is_enum_v<T>) {
    *v = static_cast<T>(rng() % EnumNames<T>::names.size());
  } else if constexpr (std::is_floating_point_v<T>) {
    *v = static_cast<T>(std::uniform_real_distribution<double>(-1e3, 1e3)(rng));
  } else if constexpr (std::is_integral_v<T>) {
    *v = static_cast<T>(rng());
  } else if constexpr (std::is_same_v<T, std::string>) {
    *v = "s" + std::to_string(rng() % 100000) + " \"quoted\"";
  } else if constexpr (msgs::is_vector<T>::value) {
    v->resize(rng() % 6);
    for (auto& e : *v) fill_value(&e, rng);
  } else if constexpr (msgs::is_std_array<T>::value) {
    for (auto& e : *v) fill_value(&e, rng);
  } else {
    fill(v, rng);
  }
}

template <class T>
void fill(T* v, std::mt19937_64& rng) {
  msgs::for_each_field(*v, [&](const char*, auto&& f) { fill_value(&f, rng); });
}

}  // namespace gust::testing
