// MCAP as a user meets it, through the programs: gust_bag convert / info / check / export
// both ways, gust_replay reading MCAP (and exiting 1 at a corrupt chunk), the recorder
// writing MCAP (gust_replay --lockstep -o out.mcap: the same outputs as into a bag), and
// the reference reader: @mcap/core (node, tests/record/mcap_reader) reads every record,
// CRC, index and statistic of our files and decodes every channel with its omgidl schema,
// and Gust reads the files @mcap/core's writer makes. One test over DDS (domain 84):
// gust_record --storage mcap killed with SIGKILL leaves a readable file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

#include "../common/child_process.hpp"
#include "gust/closed_loop/trial.hpp"
#include "gust/record/mcap.hpp"
#include "gust/record/recorder.hpp"
#include "imu_bag.hpp"

namespace gust::record {
namespace {

using gust::testing::ChildProcess;

std::string temp_path(const std::string& name) {
  const std::string p =
      (std::filesystem::temp_directory_path() / ("gust_mcap_tools_" + std::to_string(getpid()) + "_" + name)).string();
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p + s);
  return p;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Runs a program to completion; returns its exit code, its output in *out.
int run(const std::vector<std::string>& argv, std::string* out, double timeout_s = 60.0) {
  static int n = 0;
  ChildProcess p(argv, temp_path("run" + std::to_string(++n) + ".log"));
  const int rc = p.wait(timeout_s);
  *out = p.output();
  return rc;
}

std::vector<BagMessage> read_all(const RecordingReader& r) {
  std::vector<BagMessage> out;
  auto c = r.read();
  BagMessage m;
  while (c.next(&m)) out.push_back(m);
  return out;
}

// 3 s of a small flight: imu at 100 Hz and a depth cloud (a wall 3 m ahead) at 10 Hz, so
// the mapping component has something to map.
std::string flight_bag(const std::string& name) {
  const std::string path = temp_path(name);
  BagWriterOptions wo;
  wo.start_ns = 0;
  BagWriter w(path, wo);
  const MessageType& imu_type = message_type<msg::Imu>();
  const MessageType& cloud_type = message_type<msg::PointCloud>();
  const int64_t imu = w.add_topic("imu", imu_type.name, "sensor");
  const int64_t depth = w.add_topic("depth_points", cloud_type.name, "sensor");
  std::vector<uint8_t> bytes;
  for (int i = 0; i < 300; ++i) {
    const TimeNs t = 10 * kNsPerMs * (i + 1);
    msg::Imu m;
    m.header(msgs::make_header(t, static_cast<uint32_t>(i), "body"));
    m.linear_acceleration().z(9.81);
    EXPECT_TRUE(msgs::serialize_cdr(imu_type, &m, &bytes));
    w.write(imu, t, t, m.header().seq(), bytes);
    if (i % 10 != 0) continue;
    msg::PointCloud c;
    c.header(msgs::make_header(t, static_cast<uint32_t>(i / 10), "sensor"));
    c.sensor_orientation().w(1.0);
    c.sensor_position().z(1.0);
    for (int k = 0; k < 200; ++k)
      for (float v : {3.0f, -1.0f + 0.01f * static_cast<float>(k), 1.0f}) c.points().push_back(v);
    EXPECT_TRUE(msgs::serialize_cdr(cloud_type, &c, &bytes));
    w.write(depth, t, t, c.header().seq(), bytes);
  }
  w.close();
  return path;
}

TEST(McapTools, GustBagConvertsBothWaysAndReadsMcap) {
  const std::string bag = temp_path("imu.db"), mcap = temp_path("imu.mcap"), back = temp_path("back.db");
  testing::write_imu_bag(bag, 300);
  std::string out;
  ASSERT_EQ(run({GUST_BAG, "convert", bag, mcap, "--compression", "lz4"}, &out), 0) << out;
  EXPECT_NE(out.find("(mcap): 300 messages on 1 topics"), std::string::npos) << out;
  ASSERT_EQ(run({GUST_BAG, "info", mcap, "--json"}, &out), 0) << out;
  EXPECT_NE(out.find("\"format\":\"mcap\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"messages\":300,\"complete\":true"), std::string::npos) << out;
  EXPECT_NE(out.find("{\"name\":\"imu\",\"type\":\"gust::msg::Imu\",\"count\":300,\"gaps\":0}"), std::string::npos) << out;
  ASSERT_EQ(run({GUST_BAG, "check", mcap}, &out), 0) << out;
  EXPECT_NE(out.find(mcap + ": ok (300 messages, every payload decodes)"), std::string::npos) << out;
  ASSERT_EQ(run({GUST_BAG, "convert", mcap, back}, &out), 0) << out;
  EXPECT_NE(out.find("(gustbag): 300 messages"), std::string::npos) << out;
  // The same JSON export from all three files.
  const std::string j0 = temp_path("a.json"), j1 = temp_path("b.json"), j2 = temp_path("c.json");
  ASSERT_EQ(run({GUST_BAG, "export", bag, "imu", "--format", "json", "-o", j0}, &out), 0) << out;
  ASSERT_EQ(run({GUST_BAG, "export", mcap, "imu", "--format", "json", "-o", j1}, &out), 0) << out;
  ASSERT_EQ(run({GUST_BAG, "export", back, "imu", "--format", "json", "-o", j2}, &out), 0) << out;
  EXPECT_GT(read_text(j0).size(), 1000u);
  EXPECT_EQ(read_text(j0), read_text(j1));
  EXPECT_EQ(read_text(j0), read_text(j2));
  // Refuses to overwrite; a file named .mcap that is not MCAP is named as such.
  ASSERT_EQ(run({GUST_BAG, "convert", bag, mcap}, &out), 1) << out;
  EXPECT_NE(out.find(mcap + ": file exists"), std::string::npos) << out;
  const std::string junk = temp_path("junk.mcap");
  std::ofstream(junk) << "not a recording at all";
  ASSERT_EQ(run({GUST_BAG, "info", junk}, &out), 1) << out;
  EXPECT_NE(out.find(junk + ": not an MCAP file: bad magic at offset 0"), std::string::npos) << out;
}

TEST(McapTools, InfoTellsAKilledRecordingIsIncompleteAndReadsItsChunks) {
  const std::string bag = temp_path("k.db"), mcap = temp_path("k.mcap"), cut = temp_path("cut.mcap");
  testing::write_imu_bag(bag, 300);  // 3 s: chunks of at most 1 s
  std::string out;
  ASSERT_EQ(run({GUST_BAG, "convert", bag, mcap}, &out), 0) << out;
  const McapReader whole(mcap);
  ASSERT_GE(whole.chunks().size(), 3u);
  const auto& c = whole.chunks()[2];
  uint64_t before = 0;
  for (size_t i = 0; i < 2; ++i)
    for (const auto& [ch, n] : whole.chunks()[i].counts) before += n;
  const std::string b = read_text(mcap);
  std::ofstream(cut, std::ios::binary) << b.substr(0, c.offset + c.length / 2);
  ASSERT_EQ(run({GUST_BAG, "info", cut}, &out), 0) << out;
  EXPECT_NE(out.find("complete:  no (the data ends in a truncated Chunk record at offset " + std::to_string(c.offset)),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("messages:  " + std::to_string(before)), std::string::npos) << out;
  ASSERT_EQ(run({GUST_BAG, "check", cut}, &out), 0) << out;
  EXPECT_NE(out.find("ok (" + std::to_string(before) + " messages"), std::string::npos) << out;
}

TEST(McapTools, ReplayExitsOneAtACorruptChunkAfterReplayingTheOnesBefore) {
  const std::string bag = temp_path("r.db"), mcap = temp_path("r.mcap");
  testing::write_imu_bag(bag, 300);
  std::string out;
  ASSERT_EQ(run({GUST_BAG, "convert", bag, mcap, "--compression", "none"}, &out), 0) << out;
  const McapReader good(mcap);
  ASSERT_GE(good.chunks().size(), 3u);
  const auto& c = good.chunks()[1];
  uint64_t first = 0;
  for (const auto& [ch, n] : good.chunks()[0].counts) first += n;
  std::string b = read_text(mcap);
  b[c.data_offset + 40] ^= 0x20;  // a payload byte: the chunk's CRC no longer matches
  std::ofstream(mcap, std::ios::binary | std::ios::trunc) << b;
  const std::string where = mcap + ": offset " + std::to_string(c.offset) + ": Chunk record: CRC mismatch";
  ASSERT_EQ(run({GUST_REPLAY, mcap, "--lockstep", "--run", "mapping", "--json"}, &out, 120.0), 1) << out;
  EXPECT_NE(out.find("{\"published\":" + std::to_string(first) + ",\"decode_errors\":0,\"read_error\":true"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(where), std::string::npos) << out;
  ASSERT_EQ(run({GUST_BAG, "check", mcap}, &out), 1) << out;
  EXPECT_NE(out.find(where), std::string::npos) << out;
  EXPECT_NE(out.find("FAILED"), std::string::npos) << out;
}

// The recorder writing MCAP: the mapping component's outputs of a lockstep replay, into
// a bag and into MCAP, digest for digest the same.
TEST(McapTools, RecorderWritesTheSameOutputsIntoMcapAsIntoABag) {
  const std::string bag = flight_bag("in.db"), out_db = temp_path("out.db"), out_mcap = temp_path("out.mcap");
  std::string a, b;
  ASSERT_EQ(run({GUST_REPLAY, bag, "--lockstep", "--run", "mapping", "-o", out_db, "--json"}, &a, 120.0), 0) << a;
  ASSERT_EQ(run({GUST_REPLAY, bag, "--lockstep", "--run", "mapping", "-o", out_mcap, "--json"}, &b, 120.0), 0) << b;
  const auto digests = [](const std::string& log) {
    const size_t at = log.find("\"output_digests\":");
    return at == std::string::npos ? std::string() : log.substr(at, log.find('}', at) - at);
  };
  ASSERT_FALSE(digests(a).empty()) << a;
  EXPECT_EQ(digests(a), digests(b));
  const auto mcap = open_recording(out_mcap);
  ASSERT_EQ(mcap->format(), RecordingFormat::kMcap);
  EXPECT_TRUE(mcap->info().complete);
  EXPECT_EQ(mcap->check_integrity(), "");
  const auto db = open_recording(out_db);
  EXPECT_EQ(mcap->info().message_count, db->info().message_count);
  EXPECT_GT(mcap->info().message_count, 0u);
}

// gust_record --storage mcap on a live gust_sim (DDS domain 84), killed with SIGKILL once it
// has recorded for a while: the file opens, says incomplete, and its chunks check and decode.
TEST(McapTools, AKilledMcapRecorderLeavesEveryCompleteChunkReadable) {
  const std::string mcap = temp_path("killed.mcap");
  ChildProcess sim({GUST_SIM, "--scenario", GUST_SOURCE_DIR "/config/scenarios/hover.yaml", "--domain", "84",
                    "--duration", "30", "--log-level", "warn"},
                   temp_path("killed_sim.log"));
  ChildProcess rec({GUST_RECORD, "--domain", "84", "--storage", "mcap", "-o", mcap, "--include", "imu"},
                   temp_path("killed_rec.log"));
  // The first progress line comes after 5 s; chunks are written every 0.5 s.
  for (int i = 0; i < 150 && rec.output().find("samples (") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_NE(rec.output().find("samples ("), std::string::npos) << rec.output();
  rec.kill_now();
  sim.stop();
  std::string out;
  ASSERT_EQ(run({GUST_BAG, "info", mcap, "--json"}, &out), 0) << out;
  EXPECT_NE(out.find("\"format\":\"mcap\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"complete\":false"), std::string::npos) << out;
  const McapReader r(mcap);
  ASSERT_EQ(r.topics().size(), 1u);
  EXPECT_GT(r.topics()[0].message_count, 1000u);  // 400 Hz for 5 s, less the last chunk
  EXPECT_EQ(r.topics()[0].type_name, "gust::msg::Imu");
  ASSERT_EQ(run({GUST_BAG, "check", mcap}, &out), 0) << out;
  EXPECT_NE(out.find(mcap + ": ok ("), std::string::npos) << out;
}

// ------------------------------------------------------------ the reference reader

// The whole stack in lockstep (wind_corridor, the first `seconds` of its flight) with
// every topic of the catalog recorded into a bag.
std::string whole_stack_bag(const std::string& name, double seconds) {
  std::string scenario = read_text(GUST_SOURCE_DIR "/config/scenarios/wind_corridor.yaml");
  const size_t at = scenario.find("time_limit_s:");
  EXPECT_NE(at, std::string::npos);
  scenario.replace(at, scenario.find('\n', at) - at, "time_limit_s: " + std::to_string(seconds));
  const std::string scenario_file = temp_path(name + ".yaml"), path = temp_path(name);
  std::ofstream(scenario_file) << scenario;
  closed_loop::TrialSpec spec;
  spec.scenario_file = scenario_file;
  spec.config_dir = GUST_SOURCE_DIR "/config";
  spec.trace_period_s = 0.0;
  std::unique_ptr<BagWriter> writer;
  std::unique_ptr<Recorder> recorder;
  spec.on_bus = [&](Bus& bus) {
    BagWriterOptions wo;
    wo.start_ns = bus.now();
    writer = std::make_unique<BagWriter>(path, wo);
    recorder = std::make_unique<Recorder>(bus, *writer, RecorderConfig{});
  };
  closed_loop::run_trial(spec);
  EXPECT_TRUE(recorder && !recorder->failed());
  if (writer) writer->close();
  return path;
}

int run_node(const std::vector<std::string>& args, std::string* out) {
  if (std::string(GUST_NODE).empty()) {
    *out = "node or npm was not found when this build was configured: the reference reader (@mcap/core) "
           "cannot run. Install nodejs and npm (scripts/setup) and re-run cmake.";
    return -2;
  }
  std::vector<std::string> argv{GUST_NODE, GUST_MCAP_READER};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv, out, 120.0);
}

TEST(McapReference, McapCoreReadsEveryRecordCrcIndexAndDecodesEveryChannel) {
  // Imu samples, and the mapping component's outputs (other types), converted with each
  // compression.
  const std::string bag = temp_path("ref_in.db"), outputs = temp_path("ref_out.db");
  testing::write_imu_bag(bag, 300);
  const std::string flight = flight_bag("ref_flight.db");
  std::string out;
  ASSERT_EQ(run({GUST_REPLAY, flight, "--lockstep", "--run", "mapping", "-o", outputs}, &out, 120.0), 0) << out;
  ASSERT_GT(open_recording(outputs)->info().message_count, 0u);
  for (const std::string& input : {bag, flight, outputs}) {
    for (const std::string compression : {"zstd", "lz4", "none"}) {
      SCOPED_TRACE(input + " " + compression);
      const std::string mcap = temp_path("ref_" + compression + "_" + std::filesystem::path(input).stem().string() + ".mcap");
      ASSERT_EQ(run({GUST_BAG, "convert", input, mcap, "--compression", compression}, &out), 0) << out;
      ASSERT_EQ(run_node({mcap}, &out), 0) << out;
      const McapReader ours(mcap);
      const BagInfo info = ours.info();
      EXPECT_NE(out.find("\"messages\":" + std::to_string(info.message_count) + ","), std::string::npos) << out;
      EXPECT_NE(out.find("\"compressions\":[\"" + compression + "\"]"), std::string::npos) << out;
      EXPECT_NE(out.find("\"chunks\":" + std::to_string(ours.chunks().size()) + ","), std::string::npos) << out;
      for (const auto& t : info.topics) {
        const std::string entry = "\"" + t.name + "\":{\"count\":" + std::to_string(t.message_count) + ",\"schema\":\"" +
                                  t.type_name + "\",\"schemaEncoding\":\"omgidl\",\"messageEncoding\":\"cdr\"," +
                                  "\"metadata\":{\"qos\":\"" + t.qos + "\"}";
        EXPECT_NE(out.find(entry), std::string::npos) << entry << "\n" << out;
      }
    }
  }
  // The decoded fields of the first imu sample, as write_imu_bag made it.
  const std::string mcap = temp_path("ref_first.mcap");
  ASSERT_EQ(run({GUST_BAG, "convert", bag, mcap}, &out), 0) << out;
  ASSERT_EQ(run_node({mcap}, &out), 0) << out;
  EXPECT_NE(out.find("\"first\":{\"header\":{\"stamp_ns\":\"10000000\",\"seq\":0,\"frame_id\":\"body\"},"
                     "\"linear_acceleration\":{\"x\":0,\"y\":0,\"z\":0}"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("\"firstLogTime\":\"10000000\",\"firstPublishTime\":\"10000000\",\"firstSequence\":0"),
            std::string::npos)
      << out;
}

TEST(McapReference, EveryTopicOfAWholeStackFlightDecodesToTheFieldsGustBagExports) {
  // Every message of every topic: @mcap/core + the omgidl decoder on the converted file
  // against `gust_bag export --format json` of the original bag, field by field.
  const std::string bag = whole_stack_bag("stack.db", 5.0), mcap = temp_path("stack.mcap");
  std::string out;
  ASSERT_EQ(run({GUST_BAG, "convert", bag, mcap}, &out), 0) << out;
  const BagInfo info = open_recording(bag)->info();
  std::set<std::string> names;
  for (const auto& t : info.topics) names.insert(t.name);
  // The stack's own outputs are all there, not just the sensors.
  for (const char* topic : {"imu", "rotor_speeds", "pose_measurement", "depth_points", "ground_truth", "odometry",
                            "external_force", "occupancy_map", "goal", "reference_path", "planner_status", "corridor",
                            "trajectory_setpoint", "nmpc_status", "nmpc_prediction"})
    EXPECT_TRUE(names.count(topic)) << topic;
  for (const auto& t : info.topics) {
    SCOPED_TRACE(t.name);
    if (t.message_count == 0) continue;
    const std::string json = temp_path("stack_" + t.name + ".jsonl");
    ASSERT_EQ(run({GUST_BAG, "export", bag, t.name, "--format", "json", "-o", json}, &out), 0) << out;
    ASSERT_EQ(run_node({mcap, "--compare", t.name, json}, &out), 0) << out;
    EXPECT_NE(out.find("\"topic\":\"" + t.name + "\",\"schema\":\"" + t.type_name + "\",\"compared\":" +
                       std::to_string(t.message_count) + ","),
              std::string::npos)
        << out;
    std::filesystem::remove(json);
  }
  for (const std::string& f : {bag, mcap}) std::filesystem::remove(f);
}

TEST(McapReference, TheFieldComparisonFindsADifference) {
  // The comparison can fail: an export line with one field changed is named.
  const std::string bag = temp_path("diff_in.db"), mcap = temp_path("diff.mcap"), json = temp_path("diff.jsonl");
  testing::write_imu_bag(bag, 20);
  std::string out;
  ASSERT_EQ(run({GUST_BAG, "convert", bag, mcap}, &out), 0) << out;
  ASSERT_EQ(run({GUST_BAG, "export", bag, "imu", "--format", "json", "-o", json}, &out), 0) << out;
  ASSERT_EQ(run_node({mcap, "--compare", "imu", json}, &out), 0) << out;
  std::string text = read_text(json);
  const size_t line = text.find('\n') + 1;  // the second message
  const size_t at = text.find("\"z\":", text.find("linear_acceleration", line));
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 4, "1");
  std::ofstream(json, std::ios::trunc) << text;
  EXPECT_EQ(run_node({mcap, "--compare", "imu", json}, &out), 1) << out;
  EXPECT_NE(out.find("'imu' message 1: linear_acceleration.z: gust_bag has 1"), std::string::npos) << out;
}

TEST(McapReference, GustReadsWhatMcapCoresWriterWrites) {
  const std::string bag = temp_path("w_in.db"), ours = temp_path("w_ours.mcap"), theirs = temp_path("w_theirs.mcap");
  testing::write_imu_bag(bag, 300);
  std::string out;
  ASSERT_EQ(run({GUST_BAG, "convert", bag, ours}, &out), 0) << out;
  ASSERT_EQ(run_node({ours, "--rewrite", theirs}, &out), 0) << out;
  const McapReader a(ours), b(theirs);
  EXPECT_TRUE(b.complete());
  EXPECT_NE(b.library().find("@mcap/core"), std::string::npos) << b.library();
  EXPECT_EQ(b.check_integrity(), "");
  ASSERT_EQ(b.topics().size(), 1u);
  EXPECT_EQ(b.topics()[0].name, "imu");
  EXPECT_EQ(b.topics()[0].type_name, "gust::msg::Imu");
  EXPECT_EQ(b.topics()[0].qos, "sensor");
  const auto ma = read_all(a), mb = read_all(b);
  ASSERT_EQ(mb.size(), 300u);
  ASSERT_EQ(ma.size(), mb.size());
  for (size_t i = 0; i < ma.size(); ++i) {
    EXPECT_EQ(ma[i].receive_ns, mb[i].receive_ns) << i;
    EXPECT_EQ(ma[i].source_ns, mb[i].source_ns) << i;
    EXPECT_EQ(ma[i].seq, mb[i].seq) << i;
    EXPECT_EQ(ma[i].data, mb[i].data) << i;
  }
  // And gust_bag treats it like any recording.
  ASSERT_EQ(run({GUST_BAG, "check", theirs}, &out), 0) << out;
  EXPECT_NE(out.find("ok (300 messages, every payload decodes)"), std::string::npos) << out;
}

}  // namespace
}  // namespace gust::record
