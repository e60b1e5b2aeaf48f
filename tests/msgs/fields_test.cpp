// The field lists of fields.hpp checked against the IDL itself (fastddsgen's complete
// TypeObject), name by name and in order, so a field added to the IDL cannot be missed.
// Own file: the TypeObject headers clash with Eigen.
#include <gtest/gtest.h>

#include "gust/msgs/fields.hpp"
#include "commonTypeObject.h"
#include "controlTypeObject.h"
#include "estimationTypeObject.h"
#include "flight_controllerTypeObject.h"
#include "mapTypeObject.h"
#include "planningTypeObject.h"
#include "sensorsTypeObject.h"
#include "simTypeObject.h"
#include "../common/idl_fields.hpp"

namespace gust::msgs {
namespace {

using gust::testing::expect_fields_match;

TEST(Messages, FieldListsMatchTheIdl) {
  using namespace gust::msg;
#define GUST_CHECK_FIELDS(T) expect_fields_match<T>(GetComplete##T##Object());
  GUST_MESSAGE_TYPES(GUST_CHECK_FIELDS)
#undef GUST_CHECK_FIELDS
}

}  // namespace
}  // namespace gust::msgs
