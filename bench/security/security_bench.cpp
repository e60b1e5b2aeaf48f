// DDS-Security overhead: latency and CPU of Fast DDS with and without the builtin
// security plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC: everything encrypted, as
// scripts/security's governance sets it), for 1 KB and 1 MB samples.
//
// Two DdsBus participants in this process on DDS domain 109 over UDP on the loopback
// (config/dds/local.xml, intra-process delivery off for both): the "replay" identity publishes OccupancyMap samples (the
// payload in octomap_binary, the send time in header.stamp_ns), the "record" identity
// receives them; latency = receive time - send time (one clock), CPU = this process's
// CPU time over the run (both participants, every Fast DDS thread) per sample.
// The keystore is written by scripts/security into a temporary folder.
//   gust_bench_security [--samples-1kb N] [--samples-1mb N]
// Prints one line per case, then one JSON object (the last stdout line). Never asserts.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gust/core/dds_bus.hpp"
#include "gust/msgs/messages.hpp"

namespace {

struct Figures {
  double latency_us_median = 0;
  double latency_us_p90 = 0;
  double cpu_us_per_sample = 0;
  int received = 0;
  int sent = 0;
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// config/dds/local.xml with intra-process delivery off: Fast DDS hands samples between
// two plain participants of one process without the transport, but secure ones always go
// through it, so with it on the comparison would be in-process against UDP.
std::string g_profile;

bool write_profile(const std::string& path) {
  std::ifstream in(GUST_SOURCE_DIR "/config/dds/local.xml");
  std::string xml{std::istreambuf_iterator<char>(in), {}};
  const std::string root = "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">";
  const size_t at = xml.find(root);
  if (at == std::string::npos) return false;
  xml.insert(at + root.size(), "\n  <library_settings><intraprocess_delivery>OFF</intraprocess_delivery></library_settings>");
  std::ofstream out(path);
  out << xml;
  return static_cast<bool>(out);
}

gust::DdsBusOptions options(const std::string& keystore, const std::string& identity) {
  gust::DdsBusOptions o;
  o.domain_id = 109;
  o.profile_file = g_profile;
  o.participant_name = "gust_bench_security_" + identity;
  o.security_dir = keystore;
  o.security_identity = keystore.empty() ? "" : identity;
  return o;
}

// `samples` samples of `bytes` payload at `rate_hz`, after discovery (and authentication).
Figures run(const std::string& keystore, size_t bytes, int samples, double rate_hz) {
  gust::DdsBus writer_bus(options(keystore, "replay"));
  gust::DdsBus reader_bus(options(keystore, "record"));
  std::mutex mutex;
  std::vector<double> latencies;
  reader_bus.subscribe<gust::msg::OccupancyMap>("occupancy_map", [&](const gust::msg::OccupancyMap& m) {
    const double us = static_cast<double>(gust::wall_clock_ns() - m.header().stamp_ns()) / 1e3;
    std::lock_guard<std::mutex> lock(mutex);
    latencies.push_back(us);
  }, gust::QosClass::kCommand);  // the writer's QoS: a latched reader never matches a volatile writer
  auto pub = writer_bus.advertise<gust::msg::OccupancyMap>("occupancy_map", gust::QosClass::kCommand);
  std::atomic<bool> stop{false};
  std::thread reader([&] { reader_bus.spin(&stop); });
  std::thread writer_spin([&] { writer_bus.spin(&stop); });
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (pub.matched() == 0 && std::chrono::steady_clock::now() < wait_end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // handshakes and key exchange settle

  gust::msg::OccupancyMap m;
  std::vector<uint8_t> payload(bytes);
  for (size_t i = 0; i < bytes; ++i) payload[i] = static_cast<uint8_t>((i * 131u + 7u) & 0xffu);
  m.octomap_binary(payload);
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  const double cpu0 = cpu_seconds();
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < samples; ++i) {
    m.header().stamp_ns(gust::wall_clock_ns());
    m.revision(static_cast<uint64_t>(i));
    pub.publish(m);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  pub.wait_for_acknowledgments(2 * gust::kNsPerSec);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double cpu = cpu_seconds() - cpu0;
  stop = true;
  reader.join();
  writer_spin.join();
  Figures f;
  std::lock_guard<std::mutex> lock(mutex);
  f.sent = samples;
  f.received = static_cast<int>(latencies.size());
  f.latency_us_median = percentile(latencies, 0.5);
  f.latency_us_p90 = percentile(latencies, 0.9);
  f.cpu_us_per_sample = 1e6 * cpu / samples;
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  int samples_1kb = 2000;
  int samples_1mb = 100;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--samples-1kb") samples_1kb = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--samples-1mb") samples_1mb = std::max(1, std::atoi(argv[i + 1]));
    else {
      std::fprintf(stderr, "gust_bench_security: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  const std::string keystore =
      (std::filesystem::temp_directory_path() / ("gust_bench_security_" + std::to_string(getpid()))).string();
  const std::string cmd = "'" GUST_SOURCE_DIR "/scripts/security' '" + keystore + "' --identities 'replay record' > /dev/null";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "gust_bench_security: scripts/security failed\n");
    return 1;
  }
  g_profile = keystore + "/profile.xml";
  if (!write_profile(g_profile)) {
    std::fprintf(stderr, "gust_bench_security: cannot write %s from config/dds/local.xml\n", g_profile.c_str());
    return 1;
  }
  struct Case {
    const char* name;
    size_t bytes;
    int samples;
    double rate_hz;
  };
  const Case cases[] = {{"1kb", 1024, samples_1kb, 200.0}, {"1mb", 1024 * 1024, samples_1mb, 10.0}};
  std::string json = "{";
  for (const Case& c : cases) {
    const Figures plain = run("", c.bytes, c.samples, c.rate_hz);
    const Figures secure = run(keystore, c.bytes, c.samples, c.rate_hz);
    const double overhead = plain.cpu_us_per_sample > 0 ? secure.cpu_us_per_sample / plain.cpu_us_per_sample - 1 : 0;
    const double latency_overhead =
        plain.latency_us_median > 0 ? secure.latency_us_median / plain.latency_us_median - 1 : 0;
    for (const auto& [mode, f] : {std::pair{"plain", plain}, std::pair{"secure", secure}})
      std::printf("%s %s: %d/%d received, latency median %.1f us, p90 %.1f us, CPU %.1f us/sample\n", c.name, mode,
                  f.received, f.sent, f.latency_us_median, f.latency_us_p90, f.cpu_us_per_sample);
    std::printf("%s: latency overhead %+.1f %%, CPU overhead %+.1f %%\n", c.name, 100 * latency_overhead,
                100 * overhead);
    char buf[512];
    std::snprintf(buf, sizeof(buf),
                  "%s\"latency_us_median_plain_%s\": %.1f, \"latency_us_median_secure_%s\": %.1f, "
                  "\"latency_us_p90_plain_%s\": %.1f, \"latency_us_p90_secure_%s\": %.1f, "
                  "\"latency_overhead_fraction_%s\": %.3f, \"cpu_us_per_sample_plain_%s\": %.1f, "
                  "\"cpu_us_per_sample_secure_%s\": %.1f, \"cpu_overhead_fraction_%s\": %.3f, "
                  "\"received_plain_%s\": %d, \"received_secure_%s\": %d",
                  json.size() > 1 ? ", " : "", c.name, plain.latency_us_median, c.name, secure.latency_us_median,
                  c.name, plain.latency_us_p90, c.name, secure.latency_us_p90, c.name, latency_overhead, c.name,
                  plain.cpu_us_per_sample, c.name, secure.cpu_us_per_sample, c.name, overhead, c.name,
                  plain.received, c.name, secure.received);
    json += buf;
  }
  std::filesystem::remove_all(keystore);
  std::printf("%s}\n", json.c_str());
  return 0;
}
