// Every YAML file loader: the component configs as each app loads them (Config::load of
// the --config document, then finish(): unknown keys rejected), scenarios, launch files
// (with gust_launch's --set overrides) and fault plans. The contract is ConfigError with a
// message naming the origin, the key and the rule; any other exception is a finding.
#include <sstream>

#include "fuzz/entries.hpp"
#include "gust/closed_loop/fault_plan.hpp"
#include "gust/core/config.hpp"
#include "gust/corridor/corridor_component.hpp"
#include "gust/force_estimator/force_estimator_component.hpp"
#include "gust/frontend/frontend_component.hpp"
#include "gust/launch/launch_config.hpp"
#include "gust/mapping/mapping_component.hpp"
#include "gust/nmpc/nmpc_component_config.hpp"
#include "gust/record/recorder.hpp"
#include "gust/sim/scenario.hpp"
#include "gust/sim/sim_component.hpp"
#include "gust/viz/scene.hpp"

namespace gust::fuzz {

namespace {

constexpr const char* kOrigin = "<fuzz>";
// A launch text may carry gust_launch --set overrides after this line, one per line.
constexpr const char* kOverridesMarker = "\n--overrides--\n";

template <class Config>
void load_component(const std::string& text) {
  const ConfigNode root = ConfigNode::load_string(text, kOrigin);
  (void)Config::load(root);
  root.finish();
}

void load_launch(const std::string& text) {
  const size_t at = text.find(kOverridesMarker);
  std::vector<std::string> overrides;
  if (at != std::string::npos) {
    std::istringstream lines(text.substr(at + std::string(kOverridesMarker).size()));
    for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  }
  (void)launch::load_launch_string(text.substr(0, at), kOrigin, overrides);
}

struct Loader {
  std::string name;
  void (*load)(const std::string& text);
};

const std::vector<Loader>& loaders() {
  static const std::vector<Loader> l{
      {"corridor", &load_component<corridor::CorridorComponentConfig>},
      {"force_estimator", &load_component<force_estimator::ForceEstimatorComponentConfig>},
      {"frontend", &load_component<frontend::FrontendComponentConfig>},
      {"mapping", &load_component<mapping::MappingComponentConfig>},
      {"nmpc", &load_component<nmpc::NmpcComponentConfig>},
      {"record", &load_component<record::RecorderConfig>},
      {"sim", &load_component<sim::SimComponentConfig>},
      {"viz", &load_component<viz::SceneOptions>},
      {"scenario", [](const std::string& t) { (void)sim::load_scenario_string(t, kOrigin); }},
      {"launch", &load_launch},
      {"fault_plan", [](const std::string& t) { (void)closed_loop::load_fault_plan_string(t, kOrigin); }},
  };
  return l;
}

}  // namespace

const std::vector<std::string>& config_loader_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& l : loaders()) n.push_back(l.name);
    return n;
  }();
  return names;
}

std::string run_config(std::span<const uint8_t> bytes) {
  if (bytes.empty()) return "empty input";
  const Loader& loader = loaders()[bytes[0] % loaders().size()];
  const std::string text(reinterpret_cast<const char*>(bytes.data()) + 1, bytes.size() - 1);
  try {
    loader.load(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}

int fuzz_config(const uint8_t* data, size_t size) {
  (void)run_config({data, size});
  return 0;
}

}  // namespace gust::fuzz
