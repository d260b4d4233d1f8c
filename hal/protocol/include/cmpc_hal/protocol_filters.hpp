// Receive filters for one node of the protocol: the identifiers of every message the table
// (can_protocol.hpp) names that node as the receiver of, and nothing else, as few CanFilters as
// an exact cover allows (identifiers that differ in one bit share a filter whose mask leaves that
// bit out). At the default base 0x100 the controller's eleven messages take four filters. A node
// installs them at start (CanBus::set_filters), so that foreign traffic on a shared bus costs it
// nothing; a table that grows keeps its receivers' filters without anyone editing a list.
#pragma once
#include <cstddef>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::proto {

// kControllerNode (can_protocol.hpp): the DBC node the firmware's loop is.

// Writes the filters for `receiver` into out[0..count). False (count 0) when the configuration is
// invalid, no message is addressed to `receiver`, or the cover needs more than `capacity`
// filters: count 0 would mean "accept everything" to set_filters, so never pass it on then.
bool receive_filters(const ProtocolConfig& config, const char* receiver, hal::CanFilter* out, std::size_t capacity,
                     std::size_t& count);

}  // namespace cmpc::proto
