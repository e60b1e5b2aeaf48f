// Entry points of the fuzz harnesses: one per way outside bytes enter Gust. Each takes
// arbitrary bytes, feeds them to the project's real parsing and validation functions
// exactly as a process does, and returns what happened:
//   ""        the input was accepted (decoded, loaded, opened, adopted);
//   otherwise the clear error the project gave (ConfigError, BagError, decode_problem,
//             a check_* reason, a parser error string).
// Anything else -- a crash, a sanitizer report, an exception of a type the contract does
// not allow, a hang -- is a finding. The libFuzzer wrappers (fuzz_<what>.cpp, built with
// GUST_FUZZ=ON by scripts/fuzz) and the regression test (tests/fuzz, normal build, runs
// fuzz/corpus/<what>/ and fuzz/regressions/<what>/) call the same functions.
//
// Input layouts (the seed generator gust_fuzz_seeds writes seeds in them):
//   cdr         byte 0 picks the IDL type (index into GUST_MESSAGE_TYPES, modulo), the rest
//               is one CDR sample with its encapsulation header.
//   config      byte 0 picks the loader (config_loader_names(), modulo), the rest is YAML.
//   bag         a whole recording file (SQLite .gustbag or MCAP), written to a temp file.
//   topic_yaml  byte 0 picks the IDL type, the rest is gust_topic pub's YAML text.
//   octree      resolution, min_bound xyz, max_bound xyz (7 little-endian doubles, 56
//               bytes), then the OctoMap binary stream of an occupancy_map sample.
//   nmpc_input  u32 little-endian n (bit 31: the corridor arrives before the path), then
//               n bytes of a ReferencePath CDR sample, the rest a Corridor CDR sample.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace gust {
struct MessageType;
}

namespace gust::fuzz {

std::string run_cdr(std::span<const uint8_t> bytes);
std::string run_config(std::span<const uint8_t> bytes);
std::string run_bag(std::span<const uint8_t> bytes);
std::string run_topic_yaml(std::span<const uint8_t> bytes);
std::string run_octree(std::span<const uint8_t> bytes);
std::string run_nmpc_input(std::span<const uint8_t> bytes);

// The loaders of the config harness, in selector order ("corridor", ..., "fault_plan").
const std::vector<std::string>& config_loader_names();

// Every IDL type, in GUST_MESSAGE_TYPES order (the type selector of cdr and topic_yaml).
const std::vector<const MessageType*>& all_message_types();

// libFuzzer-shaped wrappers (always return 0).
int fuzz_cdr(const uint8_t* data, size_t size);
int fuzz_config(const uint8_t* data, size_t size);
int fuzz_bag(const uint8_t* data, size_t size);
int fuzz_topic_yaml(const uint8_t* data, size_t size);
int fuzz_octree(const uint8_t* data, size_t size);
int fuzz_nmpc_input(const uint8_t* data, size_t size);

}  // namespace gust::fuzz
