#include "gust/core/bus.hpp"

namespace gust {

const char* to_string(QosClass q) {
  switch (q) {
    case QosClass::kSensor:
      return "sensor (best effort, keep last, volatile)";
    case QosClass::kLatched:
      return "latched (reliable, transient local, keep last 1)";
    case QosClass::kCommand:
      return "command (reliable, keep last, volatile)";
  }
  return "?";
}

const char* to_string(Ownership o) {
  switch (o) {
    case Ownership::kShared:
      return "shared";
    case Ownership::kExclusive:
      return "exclusive";
  }
  return "?";
}

std::string Bus::resolve(const std::string& topic) const {
  if (!topic.empty() && topic.front() == '/') return topic.substr(1);
  if (vehicle_.empty()) return topic;
  return vehicle_ + "/" + topic;
}

}  // namespace gust
