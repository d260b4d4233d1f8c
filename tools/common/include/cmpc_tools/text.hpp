// Text helpers shared by the host tools: one number formatter and one shell quoter.
#pragma once
#include <charconv>
#include <cstdio>
#include <string>

namespace cmpc::tools {

// Shortest text that reads back as the same double ("0.1", "1e-300", "inf").
inline std::string format_shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// printf-style with a given conversion, e.g. format_number(v, "%.6g").
inline std::string format_number(double v, const char* conversion = "%.6g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, conversion, v);
  return buf;
}

// An argument as a POSIX shell reads it back: plain words as they are, anything else in single
// quotes (a quote inside becomes '\'').
inline std::string shell_quote(const std::string& a) {
  const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                       "0123456789_-./=:,+@%") == std::string::npos;
  if (plain) return a;
  std::string q = "'";
  for (char ch : a) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

}  // namespace cmpc::tools
