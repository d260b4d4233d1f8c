// The DBC text of the protocol, generated from the one table (cmpc_hal/can_protocol.hpp): every
// message with its E2E fields (Crc, AliveCounter) and signals, units, ranges, comments, cycle
// times, timeouts and the value tables of the enumerations. hal/protocol/cmpc.dbc is this
// function's output for the default base identifier; a test keeps the two equal.
#pragma once
#include <string>

#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::can {

std::string generate_dbc(const proto::ProtocolConfig& config = {});

// The end-to-end scheme in one sentence, named for what it is (README, DBC, messages.md).
const char* e2e_scheme();

// The same table as Markdown (hal/protocol/messages.md): messages, identifiers, periods,
// timeouts, and every signal's bits, scale, unit and range.
std::string generate_message_table(const proto::ProtocolConfig& config = {});

}  // namespace cmpc::can
