// The field lists of fields.hpp checked against the IDL itself (fastddsgen's complete
// TypeObject), name by name and in order, so a field added to the IDL cannot be missed.
// Own file: the TypeObject headers clash with Eigen.
#include <gtest/gtest.h>

#include "gust/msgs/fields.hpp"
#include "commonTypeObject.h"
#include "controlTypeObject.h"
#include "estimationTypeObject.h"
#include "mapTypeObject.h"
#include "planningTypeObject.h"
#include "sensorsTypeObject.h"
#include "simTypeObject.h"

namespace gust::msgs {
namespace {

template <class T>
void expect_fields_match(const eprosima::fastrtps::types::TypeObject* obj) {
  ASSERT_NE(obj, nullptr);
  std::vector<std::string> idl;
  for (const auto& m : obj->complete().struct_type().member_seq()) idl.push_back(m.detail().name());
  std::vector<std::string> ours;
  T sample;
  for_each_field(sample, [&](const char* n, auto&&) { ours.emplace_back(n); });
  EXPECT_EQ(idl, ours) << Reflect<T>::name;
}

TEST(Messages, FieldListsMatchTheIdl) {
  using namespace gust::msg;
#define GUST_CHECK_FIELDS(T) expect_fields_match<T>(GetComplete##T##Object());
  GUST_MESSAGE_TYPES(GUST_CHECK_FIELDS)
#undef GUST_CHECK_FIELDS
}

}  // namespace
}  // namespace gust::msgs
