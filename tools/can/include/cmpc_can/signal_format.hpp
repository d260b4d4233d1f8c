// What a person reads of a decoded signal: the value at the signal's resolution (1e-6 -> six
// decimals, trailing zeros dropped) with its unit, an enumeration's value with its name, a bit
// field's value with the names of its set bits. Used by `cmpc-can decode`, `cmpc-can monitor`
// and the DBC generator's numbers.
//   ComPosition=0.000019[m]   State=2(running)   FaultFlags=20(state_stale|fallback_x)
#pragma once
#include <cstdint>
#include <string>

#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::can {

// Decimal places that show every step of `scale` exactly (6 for 1e-6), at most 12.
int decimals_for(double scale);
// `v` with `decimals` places, trailing zeros and a trailing point dropped ("-0" reads "0").
std::string number(double v, int decimals);
// The value alone, as above: "0.000019[m]", "2(running)", "20(state_stale|fallback_x)", "0()".
std::string format_value(const proto::SignalSpec& s, std::int64_t raw, double value);
// A ControllerDiagnostics page's Value: a counter as it is ("42"), a start page at its scale and
// unit ("0.31[m/s^2]", "0.18[s]", "2(wait)"), the limit pages' reserved values named
// ("21474.83647[m/s^2](unlimited)", "-21474.83648[m/s^2](none)"; with `number_first` false, as a
// person reads them: "unlimited", "none").
std::string format_diagnostic(proto::DiagnosticPage page, std::uint64_t value, bool number_first = true);
// The page's Value as a number in its unit (what a DBC tool decodes).
double diagnostic_physical(proto::DiagnosticPage page, std::uint64_t value);
// The names of a bit field's set bits joined by '|', or an enumeration's name ("" when none).
std::string value_name(const proto::SignalSpec& s, std::int64_t raw);

}  // namespace cmpc::can
