// gust_viz_report_sample DIR: writes the synthetic report (report_fixture.hpp) to
// DIR/index.html, for the browser test.
#include <cstdio>

#include "report_fixture.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: gust_viz_report_sample DIR\n");
    return 2;
  }
  const auto data = gust::viz::sample_report_data();
  std::printf("%s\n", gust::viz::write_report(argv[1], data.rows, data.traces, data.world).c_str());
  return 0;
}
