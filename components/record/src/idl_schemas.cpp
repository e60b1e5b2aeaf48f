// The project's IDL text for MCAP Schema records (encoding "omgidl").
#include <cstring>
#include <string>

#include "gust/record/mcap.hpp"

namespace gust::record {

namespace {

struct IdlFile {
  const char* name;
  const char* text;
};

// Generated at configure time from idl/*.idl (components/record/CMakeLists.txt).
#include "gust_idl_text.inc"

// The text without its #include lines (the schema is one self-contained file).
std::string without_includes(const char* text) {
  std::string out;
  for (const char* p = text; *p;) {
    const char* eol = std::strchr(p, '\n');
    const size_t n = eol ? static_cast<size_t>(eol - p) + 1 : std::strlen(p);
    if (std::strncmp(p, "#include", 8) != 0) out.append(p, n);
    p += n;
  }
  return out;
}

bool defines(const std::string& text, const std::string& name) {
  for (const char* kind : {"struct ", "enum ", "union "}) {
    const std::string key = kind + name;
    for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
      const char next = at + key.size() < text.size() ? text[at + key.size()] : '\0';
      const bool word_start = at == 0 || text[at - 1] == '\n' || text[at - 1] == ' ' || text[at - 1] == '\t';
      if (word_start && (next == ' ' || next == '{' || next == '\n' || next == ':')) return true;
    }
  }
  return false;
}

}  // namespace

std::string idl_schema_text(const std::string& type_name) {
  const size_t sep = type_name.rfind("::");
  const std::string name = sep == std::string::npos ? type_name : type_name.substr(sep + 2);
  if (name.empty()) return {};
  const IdlFile* common = nullptr;
  for (const auto& f : kIdlFiles)
    if (std::strcmp(f.name, "common.idl") == 0) common = &f;
  for (const auto& f : kIdlFiles) {
    const std::string text = without_includes(f.text);
    if (!defines(text, name)) continue;
    if (common == nullptr || &f == common) return text;
    return without_includes(common->text) + "\n" + text;
  }
  return {};
}

}  // namespace gust::record
