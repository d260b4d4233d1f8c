// The in-memory bus of a lock-step run as a candump log (tools/can's writer: complete or absent):
// a bus node that receives every frame, drained into DIR/bus.log after each burst. Shared by
// cmpc-sil's run and cmpc-physics's.
#pragma once
#include <memory>
#include <string>

#include "cmpc_hal/memory_bus.hpp"

namespace cmpc::can {
class CandumpFileWriter;
}

namespace cmpc::sil {

class BusRecorder {
 public:
  // out_dir empty: frames are drained and dropped. Throws std::runtime_error when the log cannot
  // be opened.
  BusRecorder(hal::MemoryBusNode& node, const std::string& out_dir);
  ~BusRecorder();
  BusRecorder(const BusRecorder&) = delete;
  BusRecorder& operator=(const BusRecorder&) = delete;

  void drain();
  // Renames the finished log into place; throws std::runtime_error on a write error.
  void commit();

 private:
  hal::MemoryBusNode& node_;
  std::unique_ptr<can::CandumpFileWriter> log_;
};

}  // namespace cmpc::sil
