#include "cmpc_sil/bus_recorder.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "cmpc_can/candump.hpp"

namespace cmpc::sil {

BusRecorder::BusRecorder(hal::MemoryBusNode& node, const std::string& out_dir) : node_(node) {
  if (out_dir.empty()) return;
  std::filesystem::create_directories(out_dir);
  log_ = std::make_unique<can::CandumpFileWriter>(out_dir + "/bus.log");
  if (!log_->ok()) throw std::runtime_error("cannot write " + log_->path() + ".tmp");
}

BusRecorder::~BusRecorder() = default;

void BusRecorder::drain() {
  can::CandumpRecord rec;
  std::snprintf(rec.iface, sizeof rec.iface, "%s", "vcan0");
  hal::TimestampedFrame f;
  while (node_.receive(f) == hal::ReceiveResult::Frame)
    if (log_) {
      rec.time_ns = f.rx_time_ns;
      rec.frame = f.frame;
      log_->write(rec);
    }
}

void BusRecorder::commit() {
  if (log_ && !log_->commit()) throw std::runtime_error("error writing " + log_->path());
}

}  // namespace cmpc::sil
