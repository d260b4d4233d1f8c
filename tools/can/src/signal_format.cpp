#include "cmpc_can/signal_format.hpp"

#include <cstdio>

namespace cmpc::can {

int decimals_for(double scale) {
  double x = scale;
  for (int d = 0; d <= 12; ++d, x *= 10.0) {
    const double r = static_cast<double>(static_cast<long long>(x + 0.5));
    if (r > 0.0 && (x - r < 1e-9 * r && r - x < 1e-9 * r)) return d;
  }
  return 12;
}

std::string number(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string value_name(const proto::SignalSpec& s, std::int64_t raw) {
  if (s.names == nullptr) return "";
  if (!s.bit_field) {
    const std::int64_t i = raw - s.raw_min;
    return i >= 0 && i < s.name_count && s.names[i] != nullptr ? s.names[i] : "";
  }
  std::string n;
  for (std::size_t b = 0; b < s.name_count; ++b) {
    if ((static_cast<std::uint64_t>(raw) >> b & 1u) == 0) continue;
    if (!n.empty()) n += "|";
    n += s.names[b] != nullptr ? s.names[b] : "bit" + std::to_string(b);
  }
  return n;
}

std::string format_value(const proto::SignalSpec& s, std::int64_t raw, double value) {
  if (s.names != nullptr) return std::to_string(raw) + "(" + value_name(s, raw) + ")";
  std::string v = number(value, decimals_for(s.scale));
  if (s.unit[0] != '\0') v += std::string("[") + s.unit + "]";
  return v;
}

double diagnostic_physical(proto::DiagnosticPage page, std::uint64_t value) {
  return static_cast<double>(proto::diagnostic_signed_raw(page, value)) * proto::diagnostic_page_spec(page).scale;
}

std::string format_diagnostic(proto::DiagnosticPage page, std::uint64_t value, bool number_first) {
  const proto::DiagnosticPageSpec p = proto::diagnostic_page_spec(page);
  const std::int64_t raw = proto::diagnostic_signed_raw(page, value);
  if (p.names != nullptr)
    return std::to_string(raw) + "(" + (raw >= 0 && raw < p.name_count ? p.names[raw] : "") + ")";
  if (p.unit[0] == '\0') return std::to_string(raw);
  if (!number_first && p.is_signed && raw == proto::kStartLimitUnlimited) return "unlimited";
  if (!number_first && p.is_signed && raw == proto::kStartLimitNone) return "none";
  std::string v = number(diagnostic_physical(page, value), decimals_for(p.scale)) + "[" + p.unit + "]";
  if (p.is_signed && raw == proto::kStartLimitUnlimited) v += "(unlimited)";
  if (p.is_signed && raw == proto::kStartLimitNone) v += "(none)";
  return v;
}

}  // namespace cmpc::can
