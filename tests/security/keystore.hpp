// Test helper: a fresh DDS-Security keystore written by scripts/security into a folder
// of the test's working directory (tests never use a keystore from the repository).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace gust::testing {

// Runs `scripts/security DIR extra_args` after emptying DIR; returns DIR's absolute path.
// DIR is `name` plus this process's id: ctest runs each test in its own process, two at
// once, and two runs of the script into one folder corrupt each other's keystore.
inline std::string make_keystore(const std::string& name, const std::string& extra_args = "") {
  const std::string dir = std::filesystem::absolute(name + "_" + std::to_string(::getpid())).string();
  std::filesystem::remove_all(dir);
  const std::string cmd = std::string(GUST_SOURCE_DIR) + "/scripts/security '" + dir + "' " + extra_args + " > '" +
                          dir + ".log' 2>&1";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("scripts/security failed: see " + dir + ".log");
  return dir;
}

}  // namespace gust::testing
