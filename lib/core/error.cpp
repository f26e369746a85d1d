#include "core/error.hpp"

#include <cstdio>
#include <sstream>

namespace noctua {
namespace {

// Length of the valid UTF-8 sequence starting at s[i], 0 when it is not one
// (overlong forms, surrogates and code points above U+10FFFF are invalid).
size_t utf8_length(const std::string& s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
  if (n == 0 || c > 0xF4 || i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((b(i + k) & 0xC0) != 0x80) return 0;
  if (c == 0xE0 && b(i + 1) < 0xA0) return 0;  // overlong
  if (c == 0xED && b(i + 1) >= 0xA0) return 0;  // surrogate
  if (c == 0xF0 && b(i + 1) < 0x90) return 0;  // overlong
  if (c == 0xF4 && b(i + 1) >= 0x90) return 0;  // above U+10FFFF
  return n;
}

}  // namespace

bool is_utf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const size_t n = utf8_length(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string escape_bytes(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size();) {
    const size_t n = utf8_length(s, i);
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (n == 0 || (n == 1 && (c < 0x20 || c == 0x7F))) {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
      ++i;
    } else {
      out.append(s, i, n);
      i += n;
    }
  }
  return out;
}

std::string shorten_value(const std::string& value) {
  if (value.size() <= kMaxShownValue) return value;
  return value.substr(0, kMaxShownValue) + "... (" + std::to_string(value.size()) + " bytes)";
}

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
  add(escape_bytes(file));  // a non-UTF-8 name must not break a JSON log of the message
  if (!key.empty()) add(key + " = " + (value.empty() ? std::string("\"\"") : shorten_value(escape_bytes(value))));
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
