// gust_bag: inspect, check, export and convert recordings (SQLite bags and MCAP files,
// told apart by their content).
//   gust_bag info flight.db [--json]
//   gust_bag export flight.db external_force --format csv --output force.csv
//   gust_bag check flight.mcap          the format's integrity check (SQLite's; MCAP: every
//                                       CRC, index and the statistics), then every payload
//                                       decoded with its topic's type; each row that does
//                                       not decode is listed; exit 1 if anything failed
//   gust_bag convert flight.db flight.mcap [--compression lz4]
//   gust_bag convert flight.mcap flight.db   the output format follows the extension
//                                       (.mcap: MCAP, else the SQLite bag); every topic,
//                                       stamp, seq, payload byte, gap count and the
//                                       recording metadata are kept
#include <cstdio>
#include <fstream>
#include <iostream>

#include "gust/core/app.hpp"
#include "gust/core/log.hpp"
#include "gust/msgs/cdr.hpp"
#include "gust/msgs/flat.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/record/bag.hpp"
#include "gust/record/mcap.hpp"
#include "gust/record/bag_check.hpp"

namespace {

using gust::record::BagError;

std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n") == std::string::npos) return v;
  std::string out = "\"";
  for (char c : v) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

int info(const std::string& path, bool json) {
  const auto opened = gust::record::open_recording(path);
  const auto& reader = *opened;
  const auto i = reader.info();
  const auto meta = [&](const char* k) { return reader.metadata(k, "?"); };
  if (json) {
    std::string s = "{\"file\":\"" + path + "\",\"format\":\"" + format_name(reader.format()) +
                    "\",\"duration_s\":" + std::to_string(i.duration_s()) +
                    ",\"messages\":" + std::to_string(i.message_count) + ",\"complete\":" +
                    (i.complete ? "true" : "false") + ",\"topics\":[";
    for (size_t k = 0; k < i.topics.size(); ++k) {
      const auto& t = i.topics[k];
      s += (k ? "," : "") + std::string("{\"name\":\"") + t.name + "\",\"type\":\"" + t.type_name +
           "\",\"count\":" + std::to_string(t.message_count) + ",\"gaps\":" + std::to_string(t.gap_count) + "}";
    }
    std::cout << s << "]}" << std::endl;
    return 0;
  }
  std::printf("file:      %s\n", path.c_str());
  std::printf("format:    %s\n", format_name(reader.format()));
  std::printf("version:   %s (format %s)\n", meta("software_version").c_str(), meta("format_version").c_str());
  std::printf("vehicle:   %s\n", meta("vehicle").c_str());
  if (i.complete) std::printf("complete:  yes\n");
  else if (i.incomplete_reason.empty()) std::printf("complete:  no (recorder did not close it: data up to its last batch)\n");
  else std::printf("complete:  no (%s: every complete chunk before it is read)\n", i.incomplete_reason.c_str());
  std::printf("duration:  %.3f s\n", i.duration_s());
  std::printf("messages:  %llu\n", static_cast<unsigned long long>(i.message_count));
  std::printf("%-20s %-28s %10s %10s %8s\n", "topic", "type", "count", "rate Hz", "gaps");
  for (const auto& t : i.topics) {
    const double rate = i.duration_s() > 0 ? static_cast<double>(t.message_count) / i.duration_s() : 0.0;
    std::printf("%-20s %-28s %10llu %10.1f %8llu\n", t.name.c_str(), t.type_name.c_str(),
                static_cast<unsigned long long>(t.message_count), rate, static_cast<unsigned long long>(t.gap_count));
  }
  return 0;
}

int export_topic(const std::string& path, const std::string& topic, const std::string& format,
                 const std::string& output) {
  const auto opened = gust::record::open_recording(path);
  const auto& reader = *opened;
  const auto* t = reader.find_topic(topic);
  if (!t) throw BagError(path + ": no topic '" + topic + "' in this recording");
  const gust::MessageType* type = gust::msgs::find_message_type(t->type_name);
  if (!type) throw BagError(path + ": topic '" + topic + "' has type '" + t->type_name + "', unknown to this build");
  std::ofstream file;
  if (!output.empty()) {
    file.open(output);
    if (!file) throw std::runtime_error("cannot write " + output);
  }
  std::ostream& out = output.empty() ? std::cout : file;
  gust::record::BagQuery q;
  q.topic_ids = {t->id};
  auto cursor = reader.read(q);
  gust::record::BagMessage m;
  gust::ErasedMessage sample = gust::make_erased(*type);
  uint64_t n = 0, bad = 0;
  std::vector<std::pair<std::string, std::string>> cols;
  std::string text;
  while (cursor.next(&m)) {
    if (!gust::msgs::deserialize_cdr(*type, m.data, sample.get())) {
      ++bad;
      continue;
    }
    if (format == "csv") {
      gust::msgs::to_columns(*type, sample.get(), &cols);
      if (n == 0) {
        out << "receive_ns";
        for (const auto& c : cols) out << "," << csv_field(c.first);
        out << "\n";
      }
      out << m.receive_ns;
      for (const auto& c : cols) out << "," << csv_field(c.second);
      out << "\n";
    } else {
      gust::msgs::to_json(*type, sample.get(), &text);
      out << "{\"receive_ns\":" << m.receive_ns << ",\"msg\":" << text << "}\n";
    }
    ++n;
  }
  spdlog::info("export: {} samples of '{}' ({})", n, topic, format);
  if (bad) {
    spdlog::error("export: {} samples did not decode as {}", bad, type->name);
    return 1;
  }
  return 0;
}

int check(const std::string& path) {
  const auto opened = gust::record::open_recording(path);
  const auto& reader = *opened;
  const bool mcap = reader.format() == gust::record::RecordingFormat::kMcap;
  const std::string check_name = mcap ? "MCAP integrity check" : "SQLite integrity check";
  const std::string problem = reader.check_integrity();
  if (!problem.empty()) std::cout << path << ": " << check_name << " failed: " << problem << "\n";
  const gust::TimeNs start = reader.start_ns();
  const auto result = gust::record::check_payloads(reader, [&](const gust::record::UndecodableRow& r) {
    std::printf("%s: row %lld: topic '%s'%s sample %llu, receive_ns %lld (%.3f s): %s\n", path.c_str(),
                static_cast<long long>(r.row_id), r.topic.c_str(),
                r.type_name.empty() ? "" : (" (" + r.type_name + ")").c_str(),
                static_cast<unsigned long long>(r.index), static_cast<long long>(r.receive_ns),
                gust::to_sec(r.receive_ns - start), r.why.c_str());
  });
  std::fflush(stdout);
  if (!result.read_error.empty()) std::cout << result.read_error << "\n";
  if (problem.empty() && result.ok()) {
    std::cout << path << ": ok (" << result.rows << " messages, every payload decodes)" << std::endl;
    return 0;
  }
  std::cout << path << ": FAILED: " << result.undecodable << " of " << result.rows << " rows read do not decode"
            << (result.read_error.empty() ? "" : mcap ? "; reading stopped at a corrupt chunk" : "; reading stopped at a corrupt page")
            << (problem.empty() ? "" : "; the " + check_name + " failed") << std::endl;
  return 1;
}

int convert(const std::string& in_path, const std::string& out_path, const std::string& compression, bool overwrite) {
  const auto reader = gust::record::open_recording(in_path);
  const auto format = gust::record::format_for_path(out_path);
  gust::record::McapWriterOptions mo;
  mo.compression = compression;
  mo.library = "gust_bag convert";
  const auto r = gust::record::convert_recording(*reader, out_path, format, overwrite, &mo);
  std::printf("%s -> %s (%s): %llu messages on %zu topics%s\n", in_path.c_str(), out_path.c_str(),
              format_name(format), static_cast<unsigned long long>(r.messages), r.topics,
              r.input_complete ? "" : " (the input was incomplete: what it holds was converted)");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"gust_bag: inspect, check and export Gust recordings", "gust_bag"};
  cli.set_version_flag("--version", std::string("gust_bag ") + gust::version_string());
  cli.require_subcommand(1);
  std::string path, topic, format = "csv", output, log_level = "warn";
  bool json = false;
  cli.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical, off")->capture_default_str();
  auto* info_cmd = cli.add_subcommand("info", "topics, types, counts, rates, duration");
  info_cmd->add_option("file", path, "recording: SQLite bag or MCAP")->required()->check(CLI::ExistingFile);
  info_cmd->add_flag("--json", json, "one JSON line instead of a table");
  auto* export_cmd = cli.add_subcommand("export", "one topic to CSV (flat columns) or JSON lines");
  export_cmd->add_option("file", path, "recording: SQLite bag or MCAP")->required()->check(CLI::ExistingFile);
  export_cmd->add_option("topic", topic, "recorded topic name, e.g. external_force")->required();
  export_cmd->add_option("--format", format, "csv or json")->check(CLI::IsMember({"csv", "json"}))->capture_default_str();
  export_cmd->add_option("-o,--output", output, "file to write (default: stdout)");
  auto* check_cmd = cli.add_subcommand(
      "check", "the format's integrity check (SQLite; MCAP: CRCs, indexes), then every payload decoded with its topic's type (exit 1 on any failure)");
  check_cmd->add_option("file", path, "recording: SQLite bag or MCAP")->required()->check(CLI::ExistingFile);
  std::string out_path, compression = "zstd";
  bool overwrite = false;
  auto* convert_cmd = cli.add_subcommand(
      "convert", "copy a recording into the other format (by the output's extension: .mcap = MCAP, else SQLite)");
  convert_cmd->add_option("file", path, "recording to read")->required()->check(CLI::ExistingFile);
  convert_cmd->add_option("output", out_path, "file to write, e.g. flight.mcap or flight.db")->required();
  convert_cmd->add_option("--compression", compression, "MCAP chunk compression: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  convert_cmd->add_flag("--overwrite", overwrite, "replace an existing output file");
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;

  gust::AppOptions opt;
  opt.log_level = log_level;
  return gust::run_main("gust_bag", opt, [&]() -> int {
    if (*info_cmd) return info(path, json);
    if (*export_cmd) return export_topic(path, topic, format, output);
    if (*convert_cmd) return convert(path, out_path, compression, overwrite);
    return check(path);
  });
}
