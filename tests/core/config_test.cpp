#include <gtest/gtest.h>

#include <cstdio>

#include "gust/core/config.hpp"

namespace gust {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ReadsTypedValuesAndDefaults) {
  auto root = ConfigNode::load_string("rate: 20\nname: uav\nforce: [1, 2.5, -3]\nsub: {k: true}\n",
                                      "t.yaml");
  EXPECT_EQ(root.get<int>("rate", 1), 20);
  EXPECT_EQ(root.get<std::string>("name", ""), "uav");
  EXPECT_EQ(root.get<Eigen::Vector3d>("force", Eigen::Vector3d::Zero()), Eigen::Vector3d(1, 2.5, -3));
  EXPECT_DOUBLE_EQ(root.get<double>("absent", 4.5), 4.5);
  EXPECT_TRUE(root.child("sub").get<bool>("k", false));
  EXPECT_NO_THROW(root.finish());
}

TEST(Config, UnknownKeyIsRejectedNamingFileKeyAndAllowed) {
  auto root = ConfigNode::load_string("rate: 20\nsub: {k: 1, typo: 2}\n", "nmpc.yaml");
  root.get<int>("rate", 1);
  root.child("sub").get<int>("k", 0);
  const std::string e = error_of([&] { root.finish(); });
  EXPECT_NE(e.find("nmpc.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("'sub.typo'"), std::string::npos) << e;
  EXPECT_NE(e.find("allowed here: k"), std::string::npos) << e;
}

TEST(Config, WrongTypeMissingAndOutOfRange) {
  auto root = ConfigNode::load_string("rate: fast\nn: 1.5\nhz: 500\nv: [1, 2]\nx: .nan\n", "a.yaml");
  EXPECT_NE(error_of([&] { root.get<int>("rate", 1); }).find("key 'rate': expected an integer, got 'fast'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { root.get<int>("n", 1); }).find("expected an integer"), std::string::npos);
  EXPECT_NE(error_of([&] { root.get<int>("hz", 1, in_range(1, 100)); }).find("a value in [1, 100], got '500'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { root.get<Eigen::Vector3d>("v", Eigen::Vector3d::Zero()); }).find("list of 3"), std::string::npos);
  EXPECT_NE(error_of([&] { root.get<double>("x", 0.0); }).find("finite number"), std::string::npos);
  EXPECT_NE(error_of([&] { root.required<double>("mass"); }).find("key 'mass': required key is missing"),
            std::string::npos);
}

TEST(Config, ListsOfMapsCarryIndexInPath) {
  auto root = ConfigNode::load_string("obstacles:\n  - {type: box}\n  - {type: cyl, r: -1, colour: red}\n", "s.yaml");
  auto items = root.list("obstacles");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].get<std::string>("type", ""), "box");
  const std::string e = error_of([&] { items[1].get<double>("r", 1.0, positive()); });
  EXPECT_NE(e.find("'obstacles[1].r'"), std::string::npos) << e;
  items[1].get<std::string>("type", "");
  EXPECT_NE(error_of([&] { root.finish(); }).find("unknown key 'obstacles[1].colour' (allowed here: r, type)"), std::string::npos);
}

TEST(Config, SyntaxErrorsAndBadFilesNameTheFile) {
  EXPECT_NE(error_of([] { ConfigNode::load_string("a: [1, 2\n", "bad.yaml"); }).find("bad.yaml: YAML syntax error"),
            std::string::npos);
  EXPECT_NE(error_of([] { ConfigNode::load_string("- 1\n- 2\n", "l.yaml"); }).find("top level must be a map"),
            std::string::npos);
  EXPECT_NE(error_of([] { ConfigNode::load_file("/nonexistent/x.yaml"); }).find("cannot open"), std::string::npos);
}

TEST(Config, DuplicateKeyIsAnErrorNamingFileKeyAndBothLines) {
  // yaml-cpp alone keeps the first value and ignores the second, even an invalid one.
  EXPECT_EQ(error_of([] { ConfigNode::load_string("rate: 20\nname: a\nrate: fast\n", "nmpc.yaml"); }),
            "nmpc.yaml: duplicate key 'rate' at line 3 (first at line 1)");
  EXPECT_EQ(error_of([] { ConfigNode::load_string("rate: 20\nsub:\n  k: 1\n  j: 2\n  k: -5\n", "a.yaml"); }),
            "a.yaml: duplicate key 'sub.k' at line 5 (first at line 3)");
  // Inside a list of maps, in flow style: both on one line, so the columns are named.
  EXPECT_EQ(error_of([] { ConfigNode::load_string("obstacles:\n  - {type: box}\n  - {type: box, type: cyl}\n", "s.yaml"); }),
            "s.yaml: duplicate key 'obstacles[1].type' at line 3, column 17 (first at line 3, column 6)");
  // The same key in two different maps is fine.
  EXPECT_NO_THROW(ConfigNode::load_string("a: {k: 1}\nb: {k: 1}\nc: [{k: 1}, {k: 2}]\n", "ok.yaml"));
}

TEST(Config, DuplicateKeyInAFileNamesThePath) {
  const std::string path = ::testing::TempDir() + "/gust_config_duplicate.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("# comment\nweights:\n  position: 1.0\n  rate: 2.0\n  position: -3\n", f);
    std::fclose(f);
  }
  EXPECT_EQ(error_of([&] { ConfigNode::load_file(path); }),
            path + ": duplicate key 'weights.position' at line 5 (first at line 3)");
}

}  // namespace
}  // namespace gust
