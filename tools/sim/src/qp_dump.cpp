#include "cmpc_sim/qp_dump.hpp"

#include <stdexcept>

#ifdef CMPC_SIM_HAVE_QP_IO
#include "cmpc_qp/qp_text_format.hpp"
#endif

namespace cmpc::sim {

#ifdef CMPC_SIM_HAVE_QP_IO
struct QpDumpWriter::Impl {
  std::string path;
  std::ofstream os;
  qpio::QpFileWriter writer;
  explicit Impl(const std::string& p) : path(p), os(p), writer((check(), os)) {}
  void check() const {
    if (!os) throw std::runtime_error("cannot write " + path);
  }
};

QpDumpWriter::QpDumpWriter(const std::string& path) : impl_(std::make_unique<Impl>(path)) {}

void QpDumpWriter::write(const QpRecord& r) {
  qpio::CondensedDescription d;
  d.kind = r.kind;
  d.horizon = r.horizon;
  d.coupled = r.kind == ControllerKind::Contingency ? r.coupled : 0;
  d.diff_weight = r.diff_weight;
  d.h0 = r.h0;
  d.q0 = r.q0;
  d.A = r.A;
  d.lb = r.lb;
  d.ub = r.ub;
  d.rhs[0] = r.rhs[0];
  d.rhs[1] = r.rhs[1];
  d.soft = r.soft;
  d.rho = r.rho;
  std::string error;
  const bool has_x = !r.x.empty();
  if (!impl_->writer.write(r.k, r.t_k, d, &error, has_x ? &r.x : nullptr, has_x ? &r.objective : nullptr))
    throw std::runtime_error("--dump-qp: tick " + std::to_string(r.k) + ": " + error);
  ++written_;
}

void QpDumpWriter::close() {
  impl_->os.flush();
  if (!impl_->os) throw std::runtime_error("error writing " + impl_->path);
  impl_->os.close();
}
#else
struct QpDumpWriter::Impl {};
QpDumpWriter::QpDumpWriter(const std::string&) {
  throw std::runtime_error("--dump-qp needs the QP text library of tools/qp (cmpc_qp_io), absent from this build");
}
void QpDumpWriter::write(const QpRecord&) {}
void QpDumpWriter::close() {}
#endif

QpDumpWriter::~QpDumpWriter() = default;

}  // namespace cmpc::sim
