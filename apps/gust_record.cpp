// gust_record: records system topics into a bag (SQLite) or MCAP file.
//   gust_record --output flight.db                       every system topic
//   gust_record --output s.db --include 'imu' --include 'pose_*' --duration 60
//   gust_record --storage mcap --output flight.mcap      MCAP (Foxglove opens it)
// SIGINT/SIGTERM (or --duration) close the file cleanly; a killed recorder leaves a
// file readable up to its last committed batch (MCAP: its last written chunk; chunks are
// written at least every flush_period_s); gust_bag info tells "complete: no".
#include <chrono>
#include <iostream>

#include "gust/core/app.hpp"
#include "gust/record/mcap.hpp"
#include "gust/record/recorder.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_record: record Gust topics (CDR + stamps) into an SQLite bag or an MCAP file", "gust_record"};
  gust::AppOptions opt;
  std::string output;
  std::vector<std::string> include, exclude;
  double duration_s = 0.0;
  bool overwrite = false;
  std::string storage = "sqlite";
  gust::record::McapWriterOptions mcap;
  gust::add_common_options(cli, &opt);
  cli.add_option("-o,--output", output, "bag file to create")->required();
  cli.add_option("--include", include, "glob on topic names (repeatable; default: the config's, '*')");
  cli.add_option("--exclude", exclude, "glob on topic names to leave out (repeatable)");
  cli.add_option("--duration", duration_s, "stop after S seconds (0 = until Ctrl-C)")->check(CLI::NonNegativeNumber);
  cli.add_flag("--overwrite", overwrite, "replace an existing file");
  cli.add_option("--storage", storage, "sqlite (the Gust bag) or mcap")
      ->check(CLI::IsMember({"sqlite", "mcap"}))
      ->capture_default_str();
  cli.add_option("--compression", mcap.compression, "with --storage mcap: chunk compression, zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;

  return gust::run_main("gust_record", opt, [&]() -> int {
    auto root = gust::load_config(opt.config);
    auto config = gust::record::RecorderConfig::load(root);
    root.finish();
    if (!include.empty()) config.include = include;
    if (!exclude.empty()) config.exclude = exclude;
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_record"));
    gust::record::BagWriterOptions wo;
    wo.batch_messages = config.batch_messages;
    wo.software_version = gust::version_string();
    wo.vehicle = opt.vehicle;
    wo.start_ns = bus.now();
    // Chunks never span more than a flush period, so a kill loses at most that much.
    mcap.chunk_period = gust::from_sec(config.flush_period_s);
    mcap.library = "gust_record";
    const auto format = storage == "mcap" ? gust::record::RecordingFormat::kMcap : gust::record::RecordingFormat::kGustBag;
    const auto file = gust::record::create_recording(output, format, wo, overwrite, &mcap);
    auto& writer = *file;
    gust::record::Recorder recorder(bus, writer, config);
    if (recorder.topics().empty()) throw gust::ConfigError("no system topic matches the include/exclude patterns");
    spdlog::info("record: {} topics into {} ({})", recorder.topics().size(), output, format_name(format));
    // A progress line every 5 s.
    uint64_t last_count = 0;
    bus.timer(5 * gust::kNsPerSec, [&] {
      spdlog::info("record: {} samples ({:.0f}/s), {} gaps", recorder.recorded(),
                   static_cast<double>(recorder.recorded() - last_count) / 5.0, writer.gap_count());
      last_count = recorder.recorded();
    });
    if (duration_s > 0) bus.timer(gust::from_sec(duration_s), [&] { bus.stop(); });
    bus.timer(100 * gust::kNsPerMs, [&] {
      if (recorder.failed()) bus.stop();
    });
    bus.spin(&stop);
    writer.close();
    spdlog::info("record: closed {}: {} samples, {} gaps, {} errors", output, writer.committed_count(),
                 writer.gap_count(), recorder.errors());
    return recorder.failed() ? 1 : 0;
  });
}
