// Peer process for the DdsBus tests.
//   echo:  republish every TrajectorySetpoint from "ping" on "pong", x += 1000
//   latch: publish one Goal (x = 42) on "goal" and stay up
#include <iostream>

#include "gust/core/app.hpp"
#include "gust/msgs/messages.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"DdsBus test peer", "gust_test_dds_peer"};
  gust::AppOptions opt;
  std::string mode = "echo";
  gust::add_common_options(cli, &opt, false);
  cli.add_option("--mode", mode)->check(CLI::IsMember({"echo", "latch"}));
  CLI11_PARSE(cli, argc, argv);
  return gust::run_main("dds_peer", opt, [&] {
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "dds_peer"));
    auto pong = bus.advertise<gust::msg::TrajectorySetpoint>("pong");
    auto goal = bus.advertise<gust::msg::Goal>("goal");
    if (mode == "echo") {
      bus.subscribe<gust::msg::TrajectorySetpoint>("ping", [&](const gust::msg::TrajectorySetpoint& m) {
        gust::msg::TrajectorySetpoint r = m;
        r.position().x(m.position().x() + 1000.0);
        pong.publish(r);
      });
    } else {
      gust::msg::Goal g;
      g.x(42.0);
      goal.publish(g);
    }
    std::cout << "peer ready" << std::endl;
    bus.spin(&stop);
    return 0;
  });
}
