// --dump-qp: every tick QP the simulator solves, in the "cmpc-qp 1" text format of tools/qp.
#pragma once
#include <fstream>
#include <memory>
#include <string>

#include "cmpc_sim/closed_loop.hpp"

namespace cmpc::sim {

class QpDumpWriter {
 public:
  // Throws std::runtime_error when the file cannot be opened.
  explicit QpDumpWriter(const std::string& path);
  ~QpDumpWriter();
  void write(const QpRecord& qp);  // throws on a write error
  void close();
  long long instances_written() const { return written_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long long written_ = 0;
};

}  // namespace cmpc::sim
