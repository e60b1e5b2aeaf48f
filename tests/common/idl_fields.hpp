// A reflected field list (gust/msgs/reflect.hpp) against fastddsgen's complete
// TypeObject of the same IDL struct: names in order. Include after the TypeObject header.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gust/msgs/reflect.hpp"

namespace gust::testing {

template <class T>
void expect_fields_match(const eprosima::fastrtps::types::TypeObject* obj) {
  ASSERT_NE(obj, nullptr);
  std::vector<std::string> idl;
  for (const auto& m : obj->complete().struct_type().member_seq()) idl.push_back(m.detail().name());
  std::vector<std::string> ours;
  T sample;
  msgs::for_each_field(sample, [&](const char* n, auto&&) { ours.emplace_back(n); });
  EXPECT_EQ(idl, ours) << msgs::Reflect<T>::name;
}

}  // namespace gust::testing
