// CRC-8 SAE J1850 against published check values: the catalogue's "123456789" -> 0x4B
// (CRC-8/SAE-J1850: poly 0x1D, init 0xFF, xorout 0xFF) and the test vectors of AUTOSAR's CRC
// library specification (SWS_CRCLibrary, 8-bit SAE J1850 table); and the E2E CRC's identifier fold.
#include <cstdint>

#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/e2e.hpp"

#include <CppUTest/TestHarness.h>

using namespace cmpc::proto;

TEST_GROUP(Crc8J1850){};

TEST(Crc8J1850, CatalogueCheckValue) {
  const std::uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK_EQUAL(0x4B, crc8_j1850(text, sizeof text));
  static constexpr std::uint8_t kText[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  static_assert(crc8_j1850(kText, sizeof kText) == 0x4B, "usable at compile time");
  CHECK_EQUAL(0x00, crc8_j1850(text, 0));  // empty input: init xor xorout
}

TEST(Crc8J1850, AutosarTestVectors) {
  struct Vector {
    std::uint8_t data[9];
    std::size_t size;
    std::uint8_t crc;
  };
  const Vector vectors[] = {
      {{0x00, 0x00, 0x00, 0x00}, 4, 0x59},
      {{0xF2, 0x01, 0x83}, 3, 0x37},
      {{0x0F, 0xAA, 0x00, 0x55}, 4, 0x79},
      {{0x00, 0xFF, 0x55, 0x11}, 4, 0xB8},
      {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 9, 0xCB},
      {{0x92, 0x6B, 0x55}, 3, 0x8C},
      {{0xFF, 0xFF, 0xFF, 0xFF}, 4, 0x74},
  };
  for (const Vector& v : vectors) CHECK_EQUAL(v.crc, crc8_j1850(v.data, v.size));
}

TEST(Crc8J1850, IncrementalEqualsWhole) {
  const std::uint8_t data[] = {0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF};
  const std::uint8_t part = crc8_j1850_update(kCrc8Init, data, 4);
  CHECK_EQUAL(crc8_j1850(data, 9), static_cast<std::uint8_t>(crc8_j1850_update(part, data + 4, 5) ^ kCrc8XorOut));
}

TEST(Crc8J1850, E2eCrcFoldsTheIdentifierLowByteFirst) {
  const std::uint8_t frame[8] = {0x00, 0x05, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
  const std::uint32_t id = 0x123;
  const std::uint8_t bytes[9] = {0x23, 0x01, 0x05, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
  CHECK_EQUAL(crc8_j1850(bytes, 9), e2e_crc(id, frame));
  // Same data under another identifier: a frame routed to the wrong id fails its CRC.
  CHECK(e2e_crc(0x124, frame) != e2e_crc(id, frame));
  // Byte 0 (the CRC itself) is not covered.
  std::uint8_t other[8] = {0xAB, 0x05, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
  CHECK_EQUAL(e2e_crc(id, frame), e2e_crc(id, other));
}

TEST(Crc8J1850, EverySingleByteErrorIsDetected) {
  // CRC-8 detects every burst of <= 8 bits: any change confined to one byte changes the CRC.
  std::uint8_t frame[8] = {0x00, 0x07, 0x10, 0x20, 0x30, 0x40, 0x50, 0x60};
  const std::uint8_t good = e2e_crc(0x208, frame);
  for (int byte = 1; byte < 8; ++byte) {
    for (int mask = 1; mask < 256; ++mask) {
      frame[byte] = static_cast<std::uint8_t>(frame[byte] ^ mask);
      CHECK(e2e_crc(0x208, frame) != good);
      frame[byte] = static_cast<std::uint8_t>(frame[byte] ^ mask);
    }
  }
}
