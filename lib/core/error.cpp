#include "core/error.hpp"

#include <sstream>

namespace noctua {

std::string format_message(const std::string& stage, const std::string& file,
                           const std::string& key, const std::string& value,
                           const std::string& what) {
  std::string m;
  auto add = [&m](const std::string& part) {
    if (part.empty()) return;
    if (!m.empty()) m += ": ";
    m += part;
  };
  add(stage);
  add(file);
  if (!key.empty()) add(key + " = " + (value.empty() ? std::string("\"\"") : value));
  add(what);
  return m;
}

std::string violation(const std::string& key, double value, const std::string& why) {
  std::ostringstream s;
  s << key << " = " << value << ": " << why;
  return s.str();
}

void throw_usage(const std::string& stage, const std::string& file, const std::string& key,
                 const std::string& value, const std::string& what) {
  throw Error(ExitCode::kUsage, format_message(stage, file, key, value, what));
}

void throw_violations(const std::string& stage, const std::vector<std::string>& violations) {
  if (violations.empty()) return;
  std::string m;
  for (const auto& v : violations) m += (m.empty() ? "" : "; ") + v;
  throw Error(ExitCode::kUsage, stage.empty() ? m : stage + ": " + m);
}

void throw_runtime(const std::string& stage, const std::string& file, const std::string& what) {
  throw Error(ExitCode::kRuntime, format_message(stage, file, "", "", what));
}

}  // namespace noctua
