// gust_replay: publishes a recording (SQLite bag or MCAP, told apart by content) back at
// its original timing.
//   gust_replay flight.db                                   all topics, real time, over DDS
//   gust_replay flight.db --include imu --include rotor_speeds --include pose_measurement
//       --include depth_points                              sensors only: run the stack live
//   gust_replay flight.db --rate 2 --offset 10 --loop --remap imu:=imu_raw
//   gust_replay flight.db --lockstep --run mapping --output out.db --json
//       feeds the recording into in-process components as fast as possible, records their
//       outputs, and prints a digest per output topic: identical on every run (regression
//       use; topics carrying wall-clock solve times excepted).
// Exit 1 (in both modes) on any read error (a corrupt page: the replay stops there) or
// undecodable sample (skipped, the rest is replayed), naming the bag, the row and what
// failed; everything replayed before is kept (the --output bag is closed complete).
#include <chrono>
#include <iostream>
#include <map>
#include <optional>
#include <thread>

#include "gust/core/app.hpp"
#include "gust/core/lockstep_bus.hpp"
#include "gust/record/recorder.hpp"
#include "gust/record/replayer.hpp"
#include "in_process.hpp"

namespace {

// FNV-1a 64 per output topic over (receive time, bytes), as hex. Per topic because some
// messages carry wall-clock solve times (external_force.solve_ms, nmpc_status): those
// topics differ run to run by design, the others must not.
std::string digests_json(const std::string& path) {
  const auto opened = gust::record::open_recording(path);
  const auto& reader = *opened;
  std::map<std::string, uint64_t> h;
  const auto mix = [](uint64_t* x, const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i) *x = (*x ^ static_cast<const uint8_t*>(p)[i]) * 1099511628211ull;
  };
  auto cursor = reader.read();
  gust::record::BagMessage m;
  while (cursor.next(&m)) {
    auto [it, fresh] = h.try_emplace(reader.topic_by_id(m.topic_id)->name, 1469598103934665603ull);
    mix(&it->second, &m.receive_ns, sizeof(m.receive_ns));
    mix(&it->second, m.data.data(), m.data.size());
  }
  std::string out = "{";
  for (const auto& [topic, x] : h) {
    char hex[40];
    std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(x));
    out += (out.size() > 1 ? ",\"" : "\"") + topic + "\":\"" + hex + "\"";
  }
  return out + "}";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"gust_replay: publish a Gust recording at its original timing, or into in-process components",
               "gust_replay"};
  gust::AppOptions opt;
  std::string path, output;
  gust::record::ReplayOptions ro;
  std::vector<std::string> include, remaps, runs;
  double wait_s = 1.0;
  bool lockstep = false, json = false, overwrite = false;
  gust::add_common_options(cli, &opt, false);
  cli.add_option("file", path, "recording: SQLite bag or MCAP (told apart by content)")->required()->check(CLI::ExistingFile);
  cli.add_option("--rate", ro.rate, "playback speed factor")->capture_default_str();
  cli.add_option("--offset", ro.offset_s, "start this many seconds into the recording")->capture_default_str();
  cli.add_flag("--loop", ro.loop, "start over at the end");
  cli.add_option("--include", include, "glob on recorded topic names (repeatable; default '*')");
  cli.add_option("--exclude", ro.exclude, "glob on recorded topic names to leave out (repeatable)");
  cli.add_option("--remap", remaps, "FROM:=TO, publish recorded topic FROM as TO (repeatable)");
  cli.add_option("--wait", wait_s, "DDS: seconds for discovery before the first sample")->capture_default_str();
  cli.add_flag("--lockstep", lockstep, "run --run components in-process on the recording's clock, fast");
  cli.add_option("--run", runs,
                 "with --lockstep: COMPONENT or COMPONENT=CONFIG to run in-process (repeatable): " +
                     gust::apps::in_process_names());
  cli.add_option("-o,--output", output, "with --lockstep: file for the components' outputs (.mcap: MCAP, else SQLite)");
  cli.add_flag("--overwrite", overwrite, "replace an existing --output file");
  cli.add_flag("--json", json, "print a JSON summary line at the end");
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;

  return gust::run_main("gust_replay", opt, [&]() -> int {
    if (!include.empty()) ro.include = include;
    for (const auto& r : remaps) {
      const size_t p = r.find(":=");
      if (p == std::string::npos || p == 0 || p + 2 == r.size())
        throw gust::ConfigError("--remap '" + r + "': expected FROM:=TO");
      ro.remap[r.substr(0, p)] = r.substr(p + 2);
    }
    if (const std::string e = ro.validate(); !e.empty()) throw gust::ConfigError("replay: " + e);
    if (!lockstep && (!runs.empty() || !output.empty()))
      throw gust::ConfigError("--run and --output need --lockstep");
    const auto& stop = gust::install_stop_signals();
    const auto opened = gust::record::open_recording(path);  // SQLite bag or MCAP, by content
    const auto& reader = *opened;
    const auto info = reader.info();
    const auto t0 = std::chrono::steady_clock::now();
    std::string summary;
    std::optional<std::string> failure;  // what failed, named for the final message

    if (lockstep) {
      if (runs.empty()) throw gust::ConfigError("--lockstep needs at least one --run COMPONENT");
      // The bus clock is the recording's: replayed samples arrive at their original times.
      gust::LockstepBus bus(opt.vehicle, reader.start_ns());
      std::vector<std::unique_ptr<gust::apps::InProcessComponent>> components;
      for (const auto& r : runs) {
        const size_t eq = r.find('=');
        const std::string name = r.substr(0, eq);
        const std::string config = eq == std::string::npos ? "" : r.substr(eq + 1);
        const auto& reg = gust::apps::in_process_components();
        auto it = reg.find(name);
        if (it == reg.end())
          throw gust::ConfigError("--run '" + name + "': unknown component (built: " + gust::apps::in_process_names() + ")");
        components.push_back(it->second(bus, config));
      }
      gust::record::Replayer replayer(bus, reader, ro);
      std::unique_ptr<gust::record::RecordingWriter> writer;
      std::unique_ptr<gust::record::Recorder> recorder;
      if (!output.empty()) {
        gust::record::BagWriterOptions wo;
        wo.software_version = gust::version_string();
        wo.vehicle = opt.vehicle;
        wo.start_ns = bus.now();
        writer = gust::record::create_recording(output, gust::record::format_for_path(output), wo, overwrite);
        gust::record::RecorderConfig rc;
        rc.exclude = replayer.topics();  // the inputs are in the source file already
        recorder = std::make_unique<gust::record::Recorder>(bus, *writer, rc);
      }
      replayer.schedule_exact(bus);
      // One simulated second past the last sample lets the components finish.
      gust::TimeNs end = info.last_receive_ns + gust::kNsPerSec;
      gust::TimeNs next_progress = bus.now() + 10 * gust::kNsPerSec;
      bool cut_short = false;
      while (!stop && bus.now() < end) {
        if (!cut_short && !replayer.error().empty()) {
          // A read error ended the input: the components get their second to finish.
          cut_short = true;
          end = std::min(end, bus.now() + gust::kNsPerSec);
        }
        bus.run_until(std::min(end, bus.now() + gust::kNsPerSec));
        if (bus.now() >= next_progress) {
          spdlog::info("replay: {:.0f} of {:.0f} s", gust::to_sec(bus.now() - reader.start_ns()),
                       gust::to_sec(end - reader.start_ns()));
          next_progress += 10 * gust::kNsPerSec;
        }
      }
      if (writer) writer->close();  // complete: whatever was produced before a failure is kept
      if (replayer.failed()) failure = replayer.failure();
      summary = "{\"published\":" + std::to_string(replayer.published()) +
                ",\"decode_errors\":" + std::to_string(replayer.decode_errors()) +
                ",\"read_error\":" + (replayer.error().empty() ? "false" : "true");
      if (writer) {
        summary += ",\"outputs\":" + std::to_string(writer->committed_count()) +
                   ",\"output_digests\":" + digests_json(output);
      }
    } else {
      gust::DdsBus bus(gust::make_dds_options(opt, "gust_replay"));
      std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));  // discovery
      gust::record::Replayer replayer(bus, reader, ro);
      replayer.run_on_timer(gust::kNsPerMs);
      spdlog::info("replay: {} topics from {} ({:.1f} s at x{})", replayer.topics().size(), path, info.duration_s(),
                   ro.rate);
      bus.timer(100 * gust::kNsPerMs, [&] {
        if (replayer.finished()) bus.stop();
      });
      bus.spin(&stop);
      summary = "{\"published\":" + std::to_string(replayer.published()) +
                ",\"decode_errors\":" + std::to_string(replayer.decode_errors()) +
                ",\"read_error\":" + (replayer.error().empty() ? "false" : "true") +
                ",\"loops\":" + std::to_string(replayer.loops());
      if (replayer.failed()) failure = replayer.failure();
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary += ",\"wall_s\":" + std::to_string(wall) + "}";
    spdlog::info("replay: {}", summary);
    if (json) std::cout << summary << std::endl;
    if (failure) {
      spdlog::error("replay: FAILED: {}", *failure);
      return 1;
    }
    return 0;
  });
}
