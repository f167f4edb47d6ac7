#include "common/strings.h"

#include <algorithm>
#include <charconv>
#include <cstdio>

namespace sph {

std::string trimBlanks(std::string_view s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const size_t e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> splitTrimmed(std::string_view s, char sep, EmptyFields empty) {
  std::vector<std::string> out;
  if (s.empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t end = s.find(sep, start);
    std::string f = trimBlanks(s.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (!f.empty() || empty == EmptyFields::Keep) out.push_back(std::move(f));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return out;
}

bool parseDouble(std::string_view s, double& v) {
  if (s.empty()) return false;
  const char* b = s.data() + (s[0] == '+' ? 1 : 0);
  const auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

std::string fmtDouble(double v, int significantDigits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(significantDigits, 1, 17), v);
  return buf;
}

std::string hex64(uint64_t v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return std::string(buf).substr(16 - size_t(std::clamp(digits, 1, 16)));
}

std::string quotedForMessage(std::string_view s, size_t maxBytes) {
  std::string r = "'";
  const size_t n = std::min(s.size(), maxBytes);
  for (size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      r += char(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      r += b;
    }
  }
  if (s.size() > n) r += "...";
  return r + "'";
}

std::string shellQuote(std::string_view s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace sph
