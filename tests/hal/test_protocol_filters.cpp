// The controller's receive filters from the protocol table: for every valid base identifier, an
// identifier passes the filters exactly when the table addresses its message to the controller
// (checked over all 2048 standard identifiers), extended frames never pass, the cover fits the
// CanBus's eight filters, and a receiver the table does not name, or too little room, is refused.
#include "cmpc_hal/protocol_filters.hpp"

#include <cstring>

#include <CppUTest/TestHarness.h>

using cmpc::hal::CanBus;
using cmpc::hal::CanFilter;
using cmpc::hal::CanFrame;
namespace proto = cmpc::proto;

namespace {

bool addressed_to_controller(const proto::ProtocolConfig& c, std::uint32_t id) {
  proto::Message m;
  return proto::message_for_id(c, id, m) && std::strcmp(proto::spec(m).receiver, proto::kControllerNode) == 0;
}

// CanFilter's rule (can_bus.hpp): the masked identifiers agree and the widths match.
bool passes_any(const CanFilter* f, std::size_t n, const CanFrame& frame) {
  for (std::size_t i = 0; i < n; ++i) {
    if (frame.extended() == f[i].extended && (frame.id & f[i].mask) == (f[i].id & f[i].mask)) return true;
  }
  return false;
}

}  // namespace

TEST_GROUP(ProtocolFilters){};

TEST(ProtocolFilters, EveryBaseAdmitsExactlyTheControllersMessages) {
  std::size_t worst = 0;
  for (std::uint32_t base = 0; base + proto::kMaxIdOffset <= CanFrame::kStandardIdMask; ++base) {
    proto::ProtocolConfig c;
    c.base_id = static_cast<std::uint16_t>(base);
    CanFilter f[CanBus::kMaxFilters];
    std::size_t n = 99;
    CHECK_TRUE(proto::receive_filters(c, proto::kControllerNode, f, CanBus::kMaxFilters, n));
    CHECK(n >= 1 && n <= CanBus::kMaxFilters);
    if (n > worst) worst = n;
    for (std::uint32_t id = 0; id <= CanFrame::kStandardIdMask; ++id) {
      CanFrame frame;
      frame.id = id;
      frame.dlc = 8;
      if (passes_any(f, n, frame) != addressed_to_controller(c, id)) {
        FAIL("a filter admits a foreign identifier or drops one of the controller's");
      }
      frame.flags = CanFrame::kExtended;
      CHECK_FALSE(passes_any(f, n, frame));
    }
  }
  CHECK(worst <= CanBus::kMaxFilters);
}

TEST(ProtocolFilters, TheDefaultBaseTakesFiveFilters) {
  // 0x100: 0x100-0x101 and 0x108-0x109 (command, heartbeat, states), 0x110-0x113 (accelerometers),
  // 0x114 (the planner's heartbeat), 0x130-0x131 and 0x132 (the footstep plan's header, placement,
  // timing)
  proto::ProtocolConfig c;
  CanFilter f[CanBus::kMaxFilters];
  std::size_t n = 0;
  CHECK_TRUE(proto::receive_filters(c, proto::kControllerNode, f, CanBus::kMaxFilters, n));
  UNSIGNED_LONGS_EQUAL(5, n);
}

TEST(ProtocolFilters, UnknownReceiversBadBasesAndTooLittleRoomAreRefused) {
  proto::ProtocolConfig c;
  CanFilter f[CanBus::kMaxFilters];
  std::size_t n = 7;
  CHECK_FALSE(proto::receive_filters(c, "NOBODY", f, CanBus::kMaxFilters, n));
  UNSIGNED_LONGS_EQUAL(0, n);
  CHECK_FALSE(proto::receive_filters(c, nullptr, f, CanBus::kMaxFilters, n));
  CHECK_FALSE(proto::receive_filters(c, proto::kControllerNode, f, 1, n));  // needs two
  UNSIGNED_LONGS_EQUAL(0, n);
  CHECK_FALSE(proto::receive_filters(c, proto::kControllerNode, nullptr, CanBus::kMaxFilters, n));
  proto::ProtocolConfig bad;
  bad.base_id = 0x7F0;
  CHECK_FALSE(proto::receive_filters(bad, proto::kControllerNode, f, CanBus::kMaxFilters, n));
  // The other receivers of the table get their own covers.
  CHECK_TRUE(proto::receive_filters(c, "SUPERVISOR", f, CanBus::kMaxFilters, n));
  UNSIGNED_LONGS_EQUAL(2, n);  // 0x128-0x129, 0x12A (diagnostics)
}
