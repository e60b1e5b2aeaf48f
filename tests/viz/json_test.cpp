#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gust/viz/json.hpp"

using gust::viz::json_number;
using gust::viz::json_quote;
using gust::viz::JsonWriter;

TEST(Json, QuotesAndEscapes) {
  EXPECT_EQ(json_quote("plain"), "\"plain\"");
  EXPECT_EQ(json_quote("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_quote("line\nnext\ttab"), "\"line\\nnext\\ttab\"");
  EXPECT_EQ(json_quote(std::string("\x01", 1)), "\"\\u0001\"");
  EXPECT_EQ(json_quote("m/s\xc2\xb2"), "\"m/s\xc2\xb2\"");  // UTF-8 passes through
}

TEST(Json, NumbersNonFiniteAreNull) {
  EXPECT_EQ(json_number(1.5), "1.5");
  EXPECT_EQ(json_number(-0.0), "0");
  EXPECT_EQ(json_number(0.1 + 0.2), "0.3");
  EXPECT_EQ(json_number(1.0 / 3.0, 3), "0.333");
  EXPECT_EQ(json_number(std::nan("")), "null");
  EXPECT_EQ(json_number(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(json_number(1e20), "1e+20");
}

TEST(Json, NestedContainersGetCommas) {
  JsonWriter w;
  w.begin_object().key("type").value("pose").key("p").vec3({1, -2, 0.5});
  w.key("list").begin_array().value(1).value(true).null().begin_object().end_object().end_array();
  w.key("n").value(uint64_t{18446744073709551615ull}).key("empty").begin_array().end_array();
  w.end_object();
  EXPECT_EQ(w.depth(), 0u);
  EXPECT_EQ(w.str(),
            "{\"type\":\"pose\",\"p\":[1,-2,0.5],\"list\":[1,true,null,{}],\"n\":18446744073709551615,\"empty\":[]}");
}

TEST(Json, RawAndNumbers) {
  JsonWriter inner;
  inner.begin_array().value(2).end_array();
  JsonWriter w(3);
  w.begin_array().raw(inner.str()).numbers({3.14159, std::nan("")}).end_array();
  EXPECT_EQ(w.str(), "[[2],[3.14,null]]");
}

TEST(JsonDeath, UnbalancedEndAborts) {
  EXPECT_DEATH(
      {
        JsonWriter w;
        w.end_object();
      },
      "");
}
