// The QP exchange format "cmpc-qp 2" (version 1 is still read): tick QPs written as general sparse QPs, so that any solver can
// read them and any file can be replayed through DualActiveSetSolver. Host-only (heap, iostreams).
//
//   cmpc-qp 2
//   instance <k> n <n> meq <m> t <t_k>
//   P <nnz>            then nnz lines "<i> <j> <v>": upper triangle of P with the diagonal, 0-based
//   q <v_0> ... <v_{n-1}>
//   Aeq <nnz>          then nnz lines "<i> <j> <v>", 0-based
//   beq <v_0> ... <v_{m-1}>
//   lb <v_0> ... <v_{n-1}>
//   ub <v_0> ... <v_{n-1}>
//   x <v_0> ... <v_{n-1}>     optional reference solution
//   obj <v>                   optional objective of x
//   end
//   ... more instances ...
//   count <K>                 version 2: the last line, K = the number of instances above
// A version-2 file without its count line, or with a different count, is refused: a file cut at an
// instance boundary is detected. Version 1 ("cmpc-qp 1", no count line) is read with a warning.
// Limits: a line is at most kMaxLineBytes, a file at most kMaxFileBytes, n at most kMaxVariables.
// Problem: minimise 0.5 z'Pz + q'z s.t. Aeq z = beq, lb <= z <= ub. Numbers are written with %.17g
// (an exact round trip of every double); "inf"/"-inf" are allowed in lb/ub only.
//
// Layout of a CMPC instance (condensed_qp.hpp expanded):
//   C1: z = [U_u; U_l] (n = 2N), rows: the n_c coupling rows U_u[i] - U_l[i] = 0 (beq 0), then the
//       stability rows A'U_u = rhs[0] and A'U_l = rhs[1].
//   C2: z = U (n = N), one row A'U = rhs[0].
//   P = per branch diff_weight * C'C + h0 e_0 e_0', q = q0 at U_j[0].
// Soft (fallback) QPs are exported with their slacks as extra variables appended after z: s_j
// (one per stability row, coefficient +1 in that row), P(s_j, s_j) = 2 rho, bounds -inf/inf. So the
// file stays a plain QP whose optimum and objective are the fallback's (rho s_j^2 = 0.5 (2 rho) s_j^2).
//
// P may be given as its upper triangle or as the full symmetric matrix (every off-diagonal entry
// with its mirror of the same value); the reader folds the latter into the upper triangle.
//
// Recognition first puts the equality rows in canonical form (canonicalise()): any row order, each
// row times any nonzero factor (of either sign). It then accepts exactly the instances whose
// re-expansion reproduces the canonical form bit for bit (any order of triplets, explicit zeros
// ignored), which makes write -> read -> recognise -> write exact for files in canonical form.
// What comes back is the file's problem: h0 appears only in P(0,0) = diff_weight + h0, so it is
// recovered as a value whose sum reproduces P(0,0) exactly (not always h0's own bits), and for N = 1
// the difference weight does not appear at all and is set to 2 (the core's).
#pragma once
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "cmpc/condensed_qp.hpp"

namespace cmpc::qpio {

inline constexpr int kFormatVersion = 2;
inline constexpr std::size_t kMaxLineBytes = 1u << 20;          // 1 MiB
inline constexpr unsigned long long kMaxFileBytes = 4ull << 30;  // 4 GiB
inline constexpr int kMaxVariables = 100000;

struct Triplet {
  int row = 0;
  int col = 0;
  double value = 0.0;
};

// One instance in the general sparse form the file holds.
struct SparseQp {
  std::int64_t index = 0;  // the instance's k (the tick index for simulator dumps)
  double t = 0.0;          // t_k, s
  int n = 0;               // variables
  int m = 0;               // equality rows
  std::vector<Triplet> P;  // upper triangle incl. the diagonal, no duplicates
  std::vector<double> q;
  std::vector<Triplet> Aeq;
  std::vector<double> beq, lb, ub;
  std::vector<double> x;   // reference solution; empty when the file has none
  bool has_obj = false;
  double obj = 0.0;
  int line = 0;            // line of its "instance" header when read from a file, else 0

  // 0.5 z'Pz + q'z for z of length n.
  double objective(const std::vector<double>& z) const;
};

// A CondensedQp with run-time sizes (vectors of length horizon): the horizon-erased currency of this
// library, so the text code is compiled once for every capacity.
struct CondensedDescription {
  ControllerKind kind = ControllerKind::Contingency;
  int horizon = 0;
  int coupled = 1;  // C1 only; 0 for C2
  double diff_weight = 2.0, h0 = 0.0, q0 = 0.0;
  std::vector<double> A, lb, ub;
  double rhs[2] = {0.0, 0.0};
  bool soft = false;
  double rho = 0.0;

  int branches() const { return kind == ControllerKind::Contingency ? 2 : 1; }
  // Equality rows of its expansion.
  int expanded_rows() const { return kind == ControllerKind::Contingency ? coupled + 2 : 1; }
};

// ---- conversions to and from the core's fixed-capacity type --------------------------------------

template <typename T, int NMax>
CondensedDescription describe(const CondensedQp<T, NMax>& qp) {
  CondensedDescription d;
  d.kind = qp.kind;
  d.horizon = qp.horizon;
  d.coupled = qp.kind == ControllerKind::Contingency ? qp.coupled : 0;
  d.diff_weight = static_cast<double>(qp.diff_weight);
  d.h0 = static_cast<double>(qp.h0);
  d.q0 = static_cast<double>(qp.q0);
  const int N = qp.horizon < 0 ? 0 : (qp.horizon > NMax ? NMax : qp.horizon);
  for (int i = 0; i < N; ++i) {
    d.A.push_back(static_cast<double>(qp.A(i)));
    d.lb.push_back(static_cast<double>(qp.lb(i)));
    d.ub.push_back(static_cast<double>(qp.ub(i)));
  }
  d.rhs[0] = static_cast<double>(qp.rhs[0]);
  d.rhs[1] = static_cast<double>(qp.rhs[1]);
  d.soft = qp.soft;
  d.rho = static_cast<double>(qp.rho);
  return d;
}

// Into a CondensedQp<T, NMax> (T = float rounds every value). False with a message when the
// horizon does not fit the capacity.
template <typename T, int NMax>
[[nodiscard]] bool to_condensed(const CondensedDescription& d, CondensedQp<T, NMax>& qp,
                                std::string* error) {
  if (d.horizon < 1 || d.horizon > NMax) {
    if (error)
      *error = "horizon N = " + std::to_string(d.horizon) + " is outside the supported capacity 1.." +
               std::to_string(NMax);
    return false;
  }
  if (static_cast<int>(d.A.size()) != d.horizon || static_cast<int>(d.lb.size()) != d.horizon ||
      static_cast<int>(d.ub.size()) != d.horizon) {
    if (error) *error = "A, lb and ub must have the horizon's length";
    return false;
  }
  qp = CondensedQp<T, NMax>{};
  qp.kind = d.kind;
  qp.horizon = d.horizon;
  qp.coupled = d.kind == ControllerKind::Contingency ? d.coupled : 0;
  qp.diff_weight = static_cast<T>(d.diff_weight);
  qp.h0 = static_cast<T>(d.h0);
  qp.q0 = static_cast<T>(d.q0);
  for (int i = 0; i < d.horizon; ++i) {
    qp.A(i) = static_cast<T>(d.A[static_cast<std::size_t>(i)]);
    qp.lb(i) = static_cast<T>(d.lb[static_cast<std::size_t>(i)]);
    qp.ub(i) = static_cast<T>(d.ub[static_cast<std::size_t>(i)]);
  }
  qp.rhs[0] = static_cast<T>(d.rhs[0]);
  qp.rhs[1] = static_cast<T>(d.rhs[1]);
  qp.soft = d.soft;
  qp.rho = static_cast<T>(d.rho);
  return true;
}

// ---- expansion and recognition -------------------------------------------------------------------

// The general sparse form of `d` (index, t, x and obj left empty). False with a message when `d`
// breaks CondensedQp's invariants (sizes, A > 0, lb <= ub, finite values, rho > 0 when soft).
[[nodiscard]] bool expand(const CondensedDescription& d, SparseQp& out, std::string* error);

// The same problem with its equality rows in the writer's order and scale: coupling rows first
// (slice order, U_u[i] - U_l[i] = 0), then one stability row per branch with positive weights (and
// slack coefficient +1 when soft); the U_l row rescaled onto the U_u row when they agree to 1e-12
// relative. Variables, P, q and the bounds are unchanged, so the primal solution is the same; the
// multipliers are those of the canonical rows. A row that fits no role is left as it is (then
// recognise() names it). False only for a row that fits a role twice.
[[nodiscard]] bool canonicalise(const SparseQp& qp, SparseQp& out, std::string* error);

// The CMPC structure of a general instance (after canonicalise()), or false with one message
// naming what is wrong. The capacity is not checked here (see the template below).
[[nodiscard]] bool recognise(const SparseQp& qp, CondensedDescription& out, std::string* error);

template <int NMax>
[[nodiscard]] bool recognise(const SparseQp& qp, CondensedQp<double, NMax>& out,
                             std::string* error) {
  CondensedDescription d;
  if (!recognise(qp, d, error)) return false;
  return to_condensed(d, out, error);
}

// ---- text ---------------------------------------------------------------------------------------

// "cmpc-qp 2\n": once at the top of a file.
void write_header(std::ostream& os);
// "count <K>\n": once at the end of a version-2 file.
void write_footer(std::ostream& os, std::int64_t count);
// One "instance ... end" block.
void write_instance(std::ostream& os, const SparseQp& qp);
// The whole text (header and blocks) as a string: handy for tests and error reports.
std::string to_text(const std::vector<SparseQp>& instances);

// What a read found besides the instances.
struct ReadInfo {
  int version = 0;
  std::string warning;  // non-empty: e.g. a version-1 file, whose completeness cannot be checked
};

// Reads a whole file. On error: false and "line <L>: <what>" (instances read so far are kept).
[[nodiscard]] bool read_qp_text(std::istream& is, std::vector<SparseQp>& out, std::string* error,
                                ReadInfo* info = nullptr);
[[nodiscard]] bool read_qp_file(const std::string& path, std::vector<SparseQp>& out,
                                std::string* error, ReadInfo* info = nullptr);

// For producers such as the simulator's --dump-qp: writes the header on construction, then one
// block per call, and the count line on finish() (call it once, before closing the stream; a file
// without it is refused as cut short). The stream must outlive the writer.
class QpFileWriter {
 public:
  explicit QpFileWriter(std::ostream& os);

  // Writes tick k's QP; `x` (length of the expansion) and `obj` are an optional reference.
  template <typename T, int NMax>
  [[nodiscard]] bool write(std::int64_t k, double t_k, const CondensedQp<T, NMax>& qp,
                           std::string* error, const std::vector<double>* x = nullptr,
                           const double* obj = nullptr) {
    return write(k, t_k, describe(qp), error, x, obj);
  }
  [[nodiscard]] bool write(std::int64_t k, double t_k, const CondensedDescription& d,
                           std::string* error, const std::vector<double>* x = nullptr,
                           const double* obj = nullptr);
  std::int64_t instances_written() const { return written_; }
  void finish();

 private:
  std::ostream* os_;
  std::int64_t written_ = 0;
};

}  // namespace cmpc::qpio
