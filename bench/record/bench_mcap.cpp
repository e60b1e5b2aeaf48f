// Recording throughput: the same synthetic flight (imu-sized samples at 400 Hz, pose at
// 20 Hz, 12 kB depth clouds at 15 Hz) written into an SQLite bag and into MCAP with each
// chunk compression, then read back. Prints one JSON line (MB/s of payload, file sizes);
// never asserts.
//   gust_bench_mcap [--seconds S] [--dir DIR]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "gust/record/bag.hpp"
#include "gust/record/mcap.hpp"

namespace {

using gust::record::RecordingFormat;

struct Figures {
  double write_mb_per_s = 0, read_mb_per_s = 0, file_mb = 0;
};

// Deterministic payloads that compress like sensor data: slowly varying doubles.
std::vector<uint8_t> payload(size_t n, int i) {
  std::vector<uint8_t> b{0, 1, 0, 0};
  b.resize(n);
  for (size_t k = 4; k + 8 <= n; k += 8) {
    const double v = 0.001 * static_cast<double>(i) + 0.01 * static_cast<double>(k);
    std::memcpy(&b[k], &v, 8);
  }
  return b;
}

Figures run(const std::string& path, RecordingFormat format, const std::string& compression, double seconds) {
  gust::record::BagWriterOptions wo;
  wo.start_ns = 0;
  gust::record::McapWriterOptions mo;
  mo.compression = compression;
  std::filesystem::remove(path);
  uint64_t bytes = 0;
  const auto t0 = std::chrono::steady_clock::now();
  {
    const auto w = gust::record::create_recording(path, format, wo, true, &mo);
    const int64_t imu = w->add_topic("imu", "gust::msg::Imu", "sensor");
    const int64_t pose = w->add_topic("pose_measurement", "gust::msg::PoseMeasurement", "sensor");
    const int64_t depth = w->add_topic("depth_points", "gust::msg::PointCloud", "sensor");
    const int steps = static_cast<int>(seconds * 1200);  // 1200 Hz base tick
    for (int i = 0; i < steps; ++i) {
      const gust::TimeNs t = static_cast<gust::TimeNs>(i) * gust::kNsPerSec / 1200;
      const auto put = [&](int64_t topic, size_t n, int every) {
        if (i % every) return;
        const auto p = payload(n, i);
        w->write(topic, t, t, static_cast<uint32_t>(i / every), p);
        bytes += p.size();
      };
      put(imu, 96, 3);
      put(pose, 120, 60);
      put(depth, 12000, 80);
      if (i % 600 == 0) w->flush();  // the recorder's flush period, 0.5 s
    }
    w->close();
  }
  const auto t1 = std::chrono::steady_clock::now();
  uint64_t read_bytes = 0;
  {
    const auto r = gust::record::open_recording(path);
    auto c = r->read();
    gust::record::BagMessage m;
    while (c.next(&m)) read_bytes += m.data.size();
  }
  const auto t2 = std::chrono::steady_clock::now();
  Figures f;
  f.write_mb_per_s = static_cast<double>(bytes) / 1e6 / std::chrono::duration<double>(t1 - t0).count();
  f.read_mb_per_s = static_cast<double>(read_bytes) / 1e6 / std::chrono::duration<double>(t2 - t1).count();
  f.file_mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60.0;
  std::string dir = std::filesystem::temp_directory_path().string();
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
  }
  try {
    const std::string base = dir + "/gust_bench_mcap_" + std::to_string(getpid());
    const Figures bag = run(base + ".db", RecordingFormat::kGustBag, "none", seconds);
    const Figures zstd = run(base + "_zstd.mcap", RecordingFormat::kMcap, "zstd", seconds);
    const Figures lz4 = run(base + "_lz4.mcap", RecordingFormat::kMcap, "lz4", seconds);
    const Figures none = run(base + "_none.mcap", RecordingFormat::kMcap, "none", seconds);
    std::printf(
        "{\"bench\":\"mcap\",\"recording_s\":%.0f,\"mcap_write_mb_per_s\":%.1f,\"mcap_read_mb_per_s\":%.1f,"
        "\"mcap_file_mb\":%.2f,\"mcap_lz4_write_mb_per_s\":%.1f,\"mcap_lz4_read_mb_per_s\":%.1f,"
        "\"mcap_lz4_file_mb\":%.2f,\"mcap_none_write_mb_per_s\":%.1f,\"mcap_none_read_mb_per_s\":%.1f,"
        "\"mcap_none_file_mb\":%.2f,\"bag_write_mb_per_s\":%.1f,\"bag_read_mb_per_s\":%.1f,\"bag_file_mb\":%.2f}\n",
        seconds, zstd.write_mb_per_s, zstd.read_mb_per_s, zstd.file_mb, lz4.write_mb_per_s, lz4.read_mb_per_s,
        lz4.file_mb, none.write_mb_per_s, none.read_mb_per_s, none.file_mb, bag.write_mb_per_s, bag.read_mb_per_s,
        bag.file_mb);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gust_bench_mcap: %s\n", e.what());
    return 1;
  }
  return 0;
}
