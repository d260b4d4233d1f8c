// libFuzzer harness: the protocol decoder and receiver on arbitrary frames. Input layout: id (4
// bytes LE), dlc, flags, 8 data bytes, 8 bytes of receive time; shorter inputs are zero-padded.
// Oracles beyond "no crash, no UB": a frame that decodes Ok re-encodes to exactly the same bytes
// (the decoder accepts nothing the encoder would not write), every decoded value lies in its
// signal's range, and the receiver never calls a frame usable that decode() refuses.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "cmpc_hal/can_protocol.hpp"

using namespace cmpc::proto;

namespace {
ProtocolReceiver receiver;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::uint8_t in[22] = {};
  std::memcpy(in, data, size < sizeof in ? size : sizeof in);
  cmpc::hal::TimestampedFrame tf;
  cmpc::hal::CanFrame& f = tf.frame;
  f.id = static_cast<std::uint32_t>(in[0] | (in[1] << 8) | (in[2] << 16) | (static_cast<std::uint32_t>(in[3]) << 24));
  if ((in[4] & 0x80) != 0) f.id &= 0x7FF;  // half the inputs land on standard identifiers
  if ((in[4] & 0x40) != 0) f.id = kDefaultBaseId + (f.id % (kMaxIdOffset + 1));  // and many on ours
  f.dlc = static_cast<std::uint8_t>(in[4] & 0x0F);
  f.flags = in[5];
  std::memcpy(f.data, in + 6, 8);
  std::int64_t t = 0;
  std::memcpy(&t, in + 14, 8);
  tf.rx_time_ns = t;

  const ProtocolConfig config{};
  DecodedFrame d;
  const DecodeStatus st = decode(config, f, d);
  if (st == DecodeStatus::Ok) {
    const MessageSpec& m = spec(d.message);
    for (std::size_t i = 0; i < m.signal_count; ++i) {
      const SignalSpec& s = signal(d.message, i);
      if (d.raw[i] < s.raw_min || d.raw[i] > s.raw_max || !(d.value[i] >= s.min() && d.value[i] <= s.max())) std::abort();
    }
    cmpc::hal::CanFrame again;
    if (encode(config, d.message, d.value, d.counter, again) != EncodeStatus::Ok) std::abort();
    if (again.id != f.id || again.dlc != f.dlc || again.flags != f.flags || std::memcmp(again.data, f.data, 8) != 0) {
      std::abort();
    }
  }
  DecodedFrame r;
  const RxVerdict v = receiver.receive(tf, r);
  if (v.usable() && st != DecodeStatus::Ok) std::abort();
  (void)receiver.poll(t);
  return 0;
}
