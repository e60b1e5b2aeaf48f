// Test helper: a fresh path for a recording file, in a folder of its own per test
// program (`suite`) and process, with any earlier file and its SQLite -wal / -shm removed.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace gust::record::testing {

inline std::string temp_path(const std::string& suite, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("gust_" + suite + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

}  // namespace gust::record::testing
