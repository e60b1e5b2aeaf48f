// Components that gust_replay --lockstep (and later gust_bench) can run in-process on a
// LockstepBus, by name. Each entry builds the component from its YAML config (empty path:
// defaults), exactly as its own app does.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>

#include "gust/core/app.hpp"
#include "gust/core/bus.hpp"

#ifdef GUST_HAVE_MAPPING
#include "gust/mapping/mapping_component.hpp"
#endif
#ifdef GUST_HAVE_FORCE_ESTIMATOR
#include "gust/force_estimator/force_estimator_component.hpp"
#endif
#ifdef GUST_HAVE_FRONTEND
#include "gust/frontend/frontend_component.hpp"
#endif
#ifdef GUST_HAVE_CORRIDOR
#include "gust/corridor/corridor_component.hpp"
#endif
#ifdef GUST_HAVE_NMPC
#include "gust/nmpc/nmpc_component.hpp"
#endif

namespace gust::apps {

// Owns one running component.
struct InProcessComponent {
  virtual ~InProcessComponent() = default;
};

template <class C>
struct Holder final : InProcessComponent {
  template <class... A>
  explicit Holder(A&&... a) : component(std::forward<A>(a)...) {}
  C component;
};

using ComponentFactory = std::function<std::unique_ptr<InProcessComponent>(Bus&, const std::string& config_path)>;

// Every component has Config::load(ConfigNode) and Component(Bus&, const Config&).
template <class Component, class Config>
ComponentFactory factory() {
  return [](Bus& bus, const std::string& path) -> std::unique_ptr<InProcessComponent> {
    auto root = load_config(path);
    const auto config = Config::load(root);
    root.finish();
    return std::make_unique<Holder<Component>>(bus, config);
  };
}

inline const std::map<std::string, ComponentFactory>& in_process_components() {
  static const std::map<std::string, ComponentFactory> registry{
#ifdef GUST_HAVE_MAPPING
      {"mapping", factory<mapping::MappingComponent, mapping::MappingComponentConfig>()},
#endif
#ifdef GUST_HAVE_FORCE_ESTIMATOR
      {"force_estimator",
       factory<force_estimator::ForceEstimatorComponent, force_estimator::ForceEstimatorComponentConfig>()},
#endif
#ifdef GUST_HAVE_FRONTEND
      {"frontend", factory<frontend::FrontendComponent, frontend::FrontendComponentConfig>()},
#endif
#ifdef GUST_HAVE_CORRIDOR
      {"corridor", factory<corridor::CorridorComponent, corridor::CorridorComponentConfig>()},
#endif
#ifdef GUST_HAVE_NMPC
      {"nmpc", factory<nmpc::NmpcComponent, nmpc::NmpcComponentConfig>()},
#endif
  };
  return registry;
}

inline std::string in_process_names() {
  std::string s;
  for (const auto& [name, f] : in_process_components()) s += (s.empty() ? "" : ", ") + name;
  return s.empty() ? "(none built)" : s;
}

}  // namespace gust::apps
