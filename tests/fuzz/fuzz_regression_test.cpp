// Every committed fuzz input through the harness's entry function (fuzz/entries.hpp), in
// the normal build: the seed corpora keep the entry points exercised in CI, and every
// crasher that fuzzing found stays fixed.
//   fuzz/corpus/<harness>/NAME       real samples: accepted (outcome ""), except seeds
//                                    whose name says "truncated" (damaged on purpose:
//                                    reported) or "_default" (a default-constructed
//                                    sample, e.g. a zero quaternion: run, not judged).
//   fuzz/regressions/<harness>/NAME  crashers: must not crash or throw; when NAME.expect
//                                    exists, the outcome (the error) contains its text.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "fuzz/entries.hpp"

namespace gust::fuzz {
namespace {

namespace fs = std::filesystem;
using Entry = std::function<std::string(std::span<const uint8_t>)>;

const std::map<std::string, Entry>& harnesses() {
  static const std::map<std::string, Entry> h{
      {"cdr", run_cdr},       {"config", run_config}, {"bag", run_bag},
      {"topic_yaml", run_topic_yaml}, {"octree", run_octree}, {"nmpc_input", run_nmpc_input}};
  return h;
}

std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string read_text(const fs::path& p) {
  const auto b = read_bytes(p);
  std::string s(b.begin(), b.end());
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// The input files of a folder (sorted; .expect files are expectations, not inputs).
std::vector<fs::path> inputs(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() != ".expect") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

class FuzzInputs : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzInputs, SeedCorpusIsAccepted) {
  const Entry& entry = harnesses().at(GetParam());
  const auto files = inputs(fs::path(GUST_FUZZ_DIR) / "corpus" / GetParam());
  ASSERT_FALSE(files.empty()) << "no seeds in fuzz/corpus/" << GetParam();
  for (const auto& f : files) {
    const auto bytes = read_bytes(f);
    std::string outcome;
    ASSERT_NO_THROW(outcome = entry(bytes)) << f;
    const std::string name = f.filename().string();
    if (name.find("truncated") != std::string::npos) {
      EXPECT_NE(outcome, "") << f << ": a damaged seed must be reported";
    } else if (name.find("_default") == std::string::npos) {
      EXPECT_EQ(outcome, "") << f;
    }
  }
}

TEST_P(FuzzInputs, RegressionsGiveAClearErrorWithoutCrashing) {
  const Entry& entry = harnesses().at(GetParam());
  for (const auto& f : inputs(fs::path(GUST_FUZZ_DIR) / "regressions" / GetParam())) {
    const auto bytes = read_bytes(f);
    std::string outcome;
    ASSERT_NO_THROW(outcome = entry(bytes)) << f;
    const fs::path expect = f.string() + ".expect";
    if (fs::exists(expect)) {
      EXPECT_NE(outcome.find(read_text(expect)), std::string::npos) << f << ": got '" << outcome << "'";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Harness, FuzzInputs,
                         ::testing::Values("cdr", "config", "bag", "topic_yaml", "octree", "nmpc_input"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace gust::fuzz
