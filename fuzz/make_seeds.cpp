// gust_fuzz_seeds SOURCE_DIR OUT_DIR [SIM_SECONDS]: writes the fuzz harnesses' seed
// corpora (OUT_DIR/<harness>/, layouts in entries.hpp) from real samples. It flies one
// short closed-loop trial (config/scenarios/wind_corridor.yaml cut to SIM_SECONDS,
// default 6: take-off, mapping, a planned path and its corridor, the NMPC tracking it)
// on a LockstepBus, records every catalog topic's CDR bytes on the way, and picks a few
// samples per type. Config seeds are the project's own YAML files. Deterministic: the
// trial is. Small: clouds are cut to 8 points, large samples skipped (the whole corpus
// stays well under 2 MB).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "fuzz/entries.hpp"
#include "gust/closed_loop/trial.hpp"
#include "gust/core/bus.hpp"
#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/record/recorder.hpp"
#include "gust/record/recording.hpp"

namespace fs = std::filesystem;
using namespace gust;

namespace {

struct Sample {
  std::string topic;  // relative
  const MessageType* type;
  TimeNs receive_ns;
  std::vector<uint8_t> cdr;
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const fs::path& p, const std::vector<uint8_t>& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// One selector byte, then the payload.
std::vector<uint8_t> prefixed(size_t selector, std::span<const uint8_t> payload) {
  std::vector<uint8_t> v(payload.size() + 1);
  v[0] = static_cast<uint8_t>(selector);
  std::copy(payload.begin(), payload.end(), v.begin() + 1);
  return v;
}
std::vector<uint8_t> with_selector(size_t selector, const std::string& text) {
  return prefixed(selector, {reinterpret_cast<const uint8_t*>(text.data()), text.size()});
}

size_t type_index(const MessageType* t) {
  const auto& all = fuzz::all_message_types();
  return static_cast<size_t>(std::find(all.begin(), all.end(), t) - all.begin());
}

std::string short_name(const MessageType* t) {
  std::string n = t->name;
  return n.substr(n.rfind(':') + 1);
}

// Up to n items of v, evenly spread (first and last included).
template <class T>
std::vector<T> spread(const std::vector<T>& v, size_t n) {
  if (v.size() <= n) return v;
  std::vector<T> out;
  for (size_t i = 0; i < n; ++i) out.push_back(v[i * (v.size() - 1) / (n - 1)]);
  return out;
}

// Makes a point cloud small: 8 points of 2 x 4.
std::vector<uint8_t> shrink_cloud(const std::vector<uint8_t>& cdr) {
  msg::PointCloud c;
  if (!msgs::deserialize_cdr(message_type<msg::PointCloud>(), cdr, &c)) return cdr;
  c.points().resize(std::min<size_t>(c.points().size(), 24));
  c.width(4);
  c.height(static_cast<uint32_t>(c.points().size() / 12));
  std::vector<uint8_t> out;
  msgs::serialize_cdr(message_type<msg::PointCloud>(), &c, &out);
  return out;
}

void append_double(std::vector<uint8_t>* v, double d) {
  uint8_t b[8];
  std::memcpy(b, &d, 8);
  v->insert(v->end(), b, b + 8);
}

void config_seeds(const fs::path& source, const fs::path& out) {
  const auto& names = fuzz::config_loader_names();
  auto index = [&](const std::string& n) {
    return static_cast<size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const fs::path cfg = source / "config";
  for (const std::string n : {"corridor", "force_estimator", "frontend", "mapping", "nmpc", "sim", "viz"})
    write_file(out / "config" / (n + ".yaml"), with_selector(index(n), read_text(cfg / (n + ".yaml"))));
  write_file(out / "config" / "record.yaml",
             with_selector(index("record"), "include: ['*']\nexclude: [depth_cloud]\nflush_period_s: 0.5\nbatch_messages: 100\n"));
  for (const auto& e : fs::directory_iterator(cfg / "scenarios"))
    write_file(out / "config" / ("scenario_" + e.path().filename().string()), with_selector(index("scenario"), read_text(e.path())));
  for (const auto& e : fs::directory_iterator(cfg / "faults"))
    write_file(out / "config" / ("faults_" + e.path().filename().string()), with_selector(index("fault_plan"), read_text(e.path())));
  const std::string launch = read_text(cfg / "launch" / "demo.yaml");
  write_file(out / "config" / "launch_demo.yaml", with_selector(index("launch"), launch));
  write_file(out / "config" / "launch_demo_overrides.yaml",
             with_selector(index("launch"), launch + "\n--overrides--\ndomain=5\nnmpc.restart=never\nnmpc.args+=[-v]"));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: gust_fuzz_seeds SOURCE_DIR OUT_DIR [SIM_SECONDS]\n");
    return 2;
  }
  const fs::path source = argv[1], out = argv[2];
  const double seconds = argc > 3 ? std::atof(argv[3]) : 6.0;
  config_seeds(source, out);

  // The flight: the scenario with a short time limit.
  std::string scenario = read_text(source / "config/scenarios/wind_corridor.yaml");
  const size_t at = scenario.find("time_limit_s:");
  scenario.replace(at, scenario.find('\n', at) - at, "time_limit_s: " + std::to_string(seconds));
  const fs::path tmp = fs::temp_directory_path() / ("gust_fuzz_seeds_" + std::to_string(::getpid()) + ".yaml");
  { std::ofstream(tmp) << scenario; }

  std::vector<Sample> samples;
  closed_loop::TrialSpec spec;
  spec.scenario_file = tmp.string();
  spec.config_dir = (source / "config").string();
  spec.trace_period_s = 0.0;
  spec.on_bus = [&](Bus& bus) {
    for (const auto& t : msgs::topic_catalog()) {
      const std::string topic = t.topic;
      const MessageType* type = t.type;
      bus.subscribe_untyped(TopicSpec{bus.resolve(topic), type, type->default_qos}, [&samples, &bus, topic, type](const void* m) {
        Sample s{topic, type, bus.now(), {}};
        msgs::serialize_cdr(*type, m, &s.cdr);
        if (type == &message_type<msg::PointCloud>()) s.cdr = shrink_cloud(s.cdr);
        samples.push_back(std::move(s));
      });
    }
  };
  const auto result = closed_loop::run_trial(spec);
  fs::remove(tmp);
  std::printf("flight: %.1f s simulated, %zu samples (%s)\n", result.sim_time_s, samples.size(), result.end_reason.c_str());

  std::map<const MessageType*, std::vector<const Sample*>> by_type;
  for (const auto& s : samples)
    if (s.cdr.size() <= 48 * 1024) by_type[s.type].push_back(&s);

  for (const auto& [type, list] : by_type) {
    int i = 0;
    for (const Sample* s : spread(list, 4)) {
      write_file(out / "cdr" / (short_name(type) + "_" + std::to_string(i)), prefixed(type_index(type), s->cdr));
      ErasedMessage m = make_erased(*type);
      msgs::deserialize_cdr(*type, s->cdr, m.get());
      const std::string yaml = type->to_yaml(m.get(), -1);
      if (yaml.size() <= 8 * 1024 && i < 2)
        write_file(out / "topic_yaml" / (short_name(type) + "_" + std::to_string(i)), with_selector(type_index(type), yaml));
      ++i;
    }
  }
  // A default sample of every type, nested ones (Header, Halfspace, ...) included.
  for (const MessageType* type : fuzz::all_message_types()) {
    ErasedMessage m = make_erased(*type);
    std::vector<uint8_t> cdr;
    msgs::serialize_cdr(*type, m.get(), &cdr);
    write_file(out / "cdr" / (short_name(type) + "_default"), prefixed(type_index(type), cdr));
  }
  // Octree streams of the recorded maps.
  int i = 0;
  for (const Sample* s : spread(by_type[&message_type<msg::OccupancyMap>()], 4)) {
    msg::OccupancyMap m;
    msgs::deserialize_cdr(message_type<msg::OccupancyMap>(), s->cdr, &m);
    std::vector<uint8_t> seed;
    append_double(&seed, m.resolution());
    for (const auto* v : {&m.min_bound(), &m.max_bound()})
      for (double d : {v->x(), v->y(), v->z()}) append_double(&seed, d);
    seed.insert(seed.end(), m.octomap_binary().begin(), m.octomap_binary().end());
    write_file(out / "octree" / ("map_" + std::to_string(i++)), seed);
  }
  // Each corridor with the path it was built for.
  std::map<uint32_t, const Sample*> paths;
  i = 0;
  for (const auto& s : samples) {
    if (s.type == &message_type<msg::ReferencePath>()) {
      msg::ReferencePath p;
      msgs::deserialize_cdr(*s.type, s.cdr, &p);
      paths[p.path_id()] = &s;
    } else if (s.type == &message_type<msg::Corridor>() && i < 4) {
      msg::Corridor c;
      msgs::deserialize_cdr(*s.type, s.cdr, &c);
      const auto it = paths.find(c.path_id());
      if (it == paths.end()) continue;
      const uint32_t prefix = static_cast<uint32_t>(it->second->cdr.size()) | (i % 2 ? 0x80000000u : 0u);
      std::vector<uint8_t> seed(4);
      std::memcpy(seed.data(), &prefix, 4);
      seed.insert(seed.end(), it->second->cdr.begin(), it->second->cdr.end());
      seed.insert(seed.end(), s.cdr.begin(), s.cdr.end());
      write_file(out / "nmpc_input" / ("path_corridor_" + std::to_string(i++)), seed);
    }
  }
  // Small recordings of the flight in both formats: the first 2 samples of each topic
  // (clouds shrunk; samples over 4 KB skipped), and a truncated MCAP.
  for (const auto format : {record::RecordingFormat::kGustBag, record::RecordingFormat::kMcap}) {
    const fs::path p = out / "bag" / (std::string("flight.") + (format == record::RecordingFormat::kMcap ? "mcap" : "gustbag"));
    fs::create_directories(p.parent_path());
    fs::remove(p);
    record::BagWriterOptions options;
    options.software_version = "gust_fuzz_seeds";
    auto writer = record::create_recording(p.string(), format, options, true);
    std::map<std::string, std::pair<int64_t, int>> topics;
    for (const auto& s : samples) {
      auto it = topics.find(s.topic);
      if (it == topics.end())
        it = topics.emplace(s.topic, std::make_pair(writer->add_topic(s.topic, s.type->name, record::qos_name(s.type->default_qos)), 0)).first;
      if (it->second.second >= 2 || s.cdr.size() > 4 * 1024) continue;
      ++it->second.second;
      int64_t stamp = 0;
      uint32_t seq = 0;
      ErasedMessage m = make_erased(*s.type);
      msgs::deserialize_cdr(*s.type, s.cdr, m.get());
      const bool has_seq = msgs::header_of(*s.type, m.get(), &stamp, &seq);
      writer->write(it->second.first, s.receive_ns, stamp, seq, s.cdr, has_seq);
    }
    writer->close();
    writer.reset();
    if (format == record::RecordingFormat::kMcap) {
      std::ifstream in(p, std::ios::binary);
      std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      bytes.resize(bytes.size() / 2);
      write_file(out / "bag" / "flight_truncated.mcap", bytes);
    }
  }
  std::printf("seeds written to %s\n", out.c_str());
  return 0;
}
