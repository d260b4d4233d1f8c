#include "cmpc_sim/qp_dump.hpp"

#include <stdexcept>

#include "cmpc_qp/qp_text_format.hpp"
#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::sim {

struct QpDumpWriter::Impl {
  std::string path;
  cmpc::tools::AtomicFile file;  // complete or absent
  qpio::QpFileWriter writer;
  explicit Impl(const std::string& p) : path(p), file(p), writer(file.stream()) {}
};

QpDumpWriter::QpDumpWriter(const std::string& path) : impl_(std::make_unique<Impl>(path)) {}

void QpDumpWriter::write(const QpRecord& r) {
  std::string error;
  const bool has_x = !r.x.empty();
  if (!impl_->writer.write(r.k, r.t_k, r.qp, &error, has_x ? &r.x : nullptr, has_x ? &r.objective : nullptr))
    throw std::runtime_error("--dump-qp: tick " + std::to_string(r.k) + ": " + error);
  ++written_;
}

void QpDumpWriter::close() {
  impl_->writer.finish();
  impl_->file.commit();
}

QpDumpWriter::~QpDumpWriter() = default;

}  // namespace cmpc::sim
