// libFuzzer harness: topic_yaml (entry and input layout: fuzz/entries.hpp). Built with
// GUST_FUZZ=ON; run by scripts/fuzz.
#include "fuzz/entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { return gust::fuzz::fuzz_topic_yaml(data, size); }
