#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "gust/viz/report.hpp"
#include "report_fixture.hpp"

using namespace gust::viz;

namespace {
size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(Report, TableAndEveryFigure) {
  const auto data = sample_report_data();
  const std::string html = render_report(data.rows, data.traces, data.world);
  EXPECT_EQ(html.rfind("<!doctype html>", 0), 0u);
  EXPECT_EQ(count(html, "<tr>"), data.rows.size() + 1);  // header + rows
  EXPECT_NE(html.find("id=\"success-vs-force\""), std::string::npos);
  // One success series per method, a point per row.
  EXPECT_EQ(count(html, "class=\"series\""), 2u);
  EXPECT_EQ(count(html, "<circle cx="), data.rows.size() + data.traces.size());  // + start markers
  EXPECT_EQ(count(html, "<circle class=\"obstacle\""), data.world.cylinders.size() * data.traces.size());
  EXPECT_EQ(count(html, "class=\"figure traj\""), data.traces.size());
  EXPECT_EQ(count(html, "class=\"figure force\""), data.traces.size());
  size_t segs = 0;
  for (const auto& t : data.traces) segs += t.samples.size() - 1;
  EXPECT_EQ(count(html, "class=\"seg\""), segs);
  EXPECT_EQ(count(html, "class=\"zone\""), data.traces.size());
  EXPECT_EQ(count(html, "class=\"est\""), 3 * data.traces.size());
  // Self-contained: no script, no external resource.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http://www.w3.org/2000/svg\"") != std::string::npos, true);
  EXPECT_EQ(std::regex_search(html, std::regex("(src|href)=\"https?:")), false);
  EXPECT_NE(html.find("unaware+observer"), std::string::npos);
  EXPECT_NE(html.find("(0, 2, 0)"), std::string::npos);
}

TEST(Report, LateralAccelerationColoursTheTrajectory) {
  ReportTrace t;
  t.method = "proposed";
  for (int i = 0; i < 3; ++i) {
    ReportSample s;
    s.t_s = i;
    s.position = {double(i), 0, 1};
    s.a_cmd = {0, i == 0 ? -2.0 : 2.0, 0};
    t.samples.push_back(s);
  }
  const std::string html = render_report({}, {t}, ReportWorld{});
  // Full negative a_y -> the blue end, full positive -> the red end.
  EXPECT_NE(html.find("stroke=\"#2166ac\""), std::string::npos);
  EXPECT_NE(html.find("stroke=\"#b2182b\""), std::string::npos);
  EXPECT_NE(html.find("No rows."), std::string::npos);
}

TEST(Report, WritesIndexHtmlAndNamesUnwritableFolders) {
  const auto dir = std::filesystem::temp_directory_path() / ("gust_report_test_" + std::to_string(::getpid()));
  const auto data = sample_report_data();
  const std::string path = write_report((dir / "a" / "b").string(), data.rows, data.traces, data.world);
  EXPECT_EQ(path, (dir / "a" / "b" / "index.html").string());
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), render_report(data.rows, data.traces, data.world));
  std::ofstream(dir / "file") << "x";
  try {
    write_report((dir / "file" / "sub").string(), data.rows, data.traces, data.world);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file/sub"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
