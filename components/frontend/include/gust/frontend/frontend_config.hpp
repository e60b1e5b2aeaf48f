// The frontend's whole configuration (config/frontend.yaml): search options, replanning
// thresholds and the reference sampling, loaded strictly (unknown keys rejected).
//
//   reference_dt: 0.05     # s, spacing of reference_path samples
//   search: {...}          # SearchOptions (search_options.hpp)
//   replan: {...}          # ReplanOptions (replan_state_machine.hpp)
#pragma once

#include <string>

#include "gust/frontend/replan_state_machine.hpp"
#include "gust/frontend/search_options.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::frontend {

struct FrontendConfig {
  // s, spacing of the uniform samples published in reference_path (the NMPC's 50 ms
  // stage spacing by default). Key `reference_dt`, in [0.005, 0.5].
  double reference_dt = 0.05;
  SearchOptions search;
  ReplanOptions replan;

  // Empty when valid, else "section.field = value: must be rule".
  std::string validate() const;
  // Reads every key of `root` (all optional); does not call finish().
  static FrontendConfig load(const ConfigNode& root);
  // Load, then finish(): throws gust::ConfigError naming the file and key on an unknown
  // key, a wrong type or a bad value.
  static FrontendConfig load_file(const std::string& path);
  static FrontendConfig load_string(const std::string& yaml, const std::string& origin);
};

}  // namespace gust::frontend
