// The "cmpc-qp 1" exchange format (tools/qp): bit-exact round trips, recognition of the CMPC
// structure in any triplet order, one clear refusal for anything else, parse errors with their
// line, and the expansion matching the contract's dense formulas.
#include <algorithm>
#include <cstring>
#include <memory>
#include <sstream>

#include "cmpc_qp/qp_family.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace cmpc::qpio;
using cmpc::CondensedQp;
using solver_test::sz;

namespace {

FamilyInstance instance(std::uint64_t i, int nmin = 1, int nmax = 40) {
  FamilyOptions o;
  o.horizon_min = nmin;
  o.horizon_max = nmax;
  o.p_soft = 0.3;
  return generate_instance(instance_seed(99, i), o);
}

SparseQp expanded(const CondensedDescription& d) {
  SparseQp s;
  std::string err;
  CHECK_TEXT(expand(d, s, &err), err.c_str());
  return s;
}

std::vector<SparseQp> parse(const std::string& text, std::string* err) {
  std::istringstream is(text);
  std::vector<SparseQp> out;
  if (!read_qp_text(is, out, err)) out.clear();
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check_same(const CondensedDescription& a, const CondensedDescription& b) {
  CHECK(a.kind == b.kind);
  LONGS_EQUAL(a.horizon, b.horizon);
  LONGS_EQUAL(a.coupled, b.coupled);
  if (a.horizon > 1) CHECK(same_bits(a.diff_weight, b.diff_weight));
  // h0 only appears as P(0,0) = diff_weight + h0, so it comes back as a value whose sum reproduces
  // P(0,0) bit for bit (the file is what round-trips exactly), not necessarily h0's own bits.
  if (a.horizon > 1) CHECK(same_bits(a.diff_weight + a.h0, b.diff_weight + b.h0));
  else CHECK(same_bits(a.h0, b.h0));
  CHECK(same_bits(a.q0, b.q0));
  for (int i = 0; i < a.horizon; ++i) {
    CHECK(same_bits(a.A[sz(i)], b.A[sz(i)]));
    CHECK(same_bits(a.lb[sz(i)], b.lb[sz(i)]));
    CHECK(same_bits(a.ub[sz(i)], b.ub[sz(i)]));
  }
  for (int j = 0; j < a.branches(); ++j) CHECK(same_bits(a.rhs[j], b.rhs[j]));
  CHECK(a.soft == b.soft);
  if (a.soft) CHECK(same_bits(a.rho, b.rho));
}

// Recognition must fail with a message containing `needle`.
void refused(const SparseQp& s, const char* needle) {
  CondensedDescription d;
  std::string err;
  CHECK_FALSE_TEXT(recognise(s, d, &err), needle);
  CHECK_TEXT(err.find(needle) != std::string::npos, ("message was: " + err).c_str());
}

}  // namespace

TEST_GROUP(QpTextFormat){};

TEST(QpTextFormat, WriteReadRecogniseWriteIsBitExact) {
  std::vector<SparseQp> all;
  for (std::uint64_t i = 0; i < 300; ++i) {
    const FamilyInstance inst = instance(i);
    SparseQp s = expanded(inst.qp);
    s.index = static_cast<std::int64_t>(i) - 5;
    s.t = 0.01 * static_cast<double>(i);
    if (i % 2 == 0) {  // some with a reference point
      s.x.assign(sz(s.n), 0.1 / 3.0);
      s.has_obj = true;
      s.obj = s.objective(s.x);
    }
    all.push_back(s);
  }
  const std::string text = to_text(all);
  std::string err;
  const std::vector<SparseQp> back = parse(text, &err);
  CHECK_TEXT(err.empty(), err.c_str());
  LONGS_EQUAL(all.size(), back.size());
  std::vector<SparseQp> again;
  for (std::size_t i = 0; i < back.size(); ++i) {
    CondensedDescription d;
    CHECK_TEXT(recognise(back[i], d, &err), err.c_str());
    check_same(instance(i).qp, d);
    SparseQp s = expanded(d);
    s.index = back[i].index;
    s.t = back[i].t;
    s.x = back[i].x;
    s.has_obj = back[i].has_obj;
    s.obj = back[i].obj;
    CHECK(same_bits(s.t, all[i].t));
    again.push_back(s);
  }
  CHECK(text == to_text(again));  // byte for byte
}

TEST(QpTextFormat, FixedCapacityConversionAndTheWriterClass) {
  const FamilyInstance inst = instance(3, 30, 30);
  auto qp = std::make_unique<CondensedQp<double, 64>>();
  std::string err;
  CHECK(to_condensed(inst.qp, *qp, &err));
  std::ostringstream os;
  QpFileWriter w(os);
  CHECK(w.write(42, 0.42, *qp, &err));
  LONGS_EQUAL(1, w.instances_written());
  w.finish();  // the count line: without it the file reads as cut short
  const std::vector<SparseQp> back = parse(os.str(), &err);
  LONGS_EQUAL(1, back.size());
  LONGS_EQUAL(42, back[0].index);
  auto again = std::make_unique<CondensedQp<double, 64>>();
  CHECK_TEXT(recognise<64>(back[0], *again, &err), err.c_str());
  check_same(describe(*qp), describe(*again));
  // Capacity: the same instance does not fit a solver of horizon 20.
  auto small = std::make_unique<CondensedQp<double, 20>>();
  CHECK_FALSE(recognise<20>(back[0], *small, &err));
  CHECK_TEXT(err.find("capacity") != std::string::npos, err.c_str());
  // A reference x of the wrong length is refused by the writer.
  std::vector<double> x(3, 0.0);
  CHECK_FALSE(w.write(43, 0.0, *qp, &err, &x));
}

TEST(QpTextFormat, AnyTripletOrderIsRecognised) {
  for (std::uint64_t i = 0; i < 50; ++i) {
    const FamilyInstance inst = instance(i);
    SparseQp s = expanded(inst.qp);
    SplitMix r(i);
    for (auto* t : {&s.P, &s.Aeq})
      for (std::size_t k = t->size(); k > 1; --k) std::swap((*t)[k - 1], (*t)[static_cast<std::size_t>(r.next() % k)]);
    for (int j = s.n - 1; j >= 0; --j)  // explicit zeros carry no structure
      if (std::none_of(s.P.begin(), s.P.end(), [j](const Triplet& t) { return t.row == 0 && t.col == j; })) {
        s.P.push_back({0, j, 0.0});
        break;
      }
    std::string err;
    const std::vector<SparseQp> back = parse(to_text({s}), &err);
    CHECK_TEXT(err.empty(), err.c_str());
    CondensedDescription d;
    CHECK_TEXT(recognise(back[0], d, &err), err.c_str());
    check_same(inst.qp, d);
  }
}

TEST(QpTextFormat, ExpansionIsTheContractsDenseProblem) {
  for (std::uint64_t i = 0; i < 60; ++i) {
    const FamilyInstance inst = instance(i);
    auto qp = std::make_unique<CondensedQp<double, 40>>();
    std::string err;
    CHECK(to_condensed(inst.qp, *qp, &err));
    const cmpc_ref::DenseQp dense = solver_test::dense_expansion(*qp);
    const SparseQp s = expanded(inst.qp);
    LONGS_EQUAL(dense.n, s.n);
    LONGS_EQUAL(dense.m, s.m);
    std::vector<double> P(sz(s.n * s.n), 0.0), A(sz(s.m * s.n), 0.0);
    for (const Triplet& e : s.P) {
      P[sz(e.row * s.n + e.col)] = e.value;
      P[sz(e.col * s.n + e.row)] = e.value;
    }
    for (const Triplet& e : s.Aeq) A[sz(e.row * s.n + e.col)] = e.value;
    for (std::size_t k = 0; k < P.size(); ++k) DOUBLES_EQUAL(dense.P[k], P[k], 1e-15 * (1.0 + std::fabs(P[k])));
    for (std::size_t k = 0; k < A.size(); ++k) DOUBLES_EQUAL(dense.A[k], A[k], 0.0);
    for (int k = 0; k < s.n; ++k) {
      DOUBLES_EQUAL(dense.q[sz(k)], s.q[sz(k)], 0.0);
      CHECK(dense.lb[sz(k)] == s.lb[sz(k)] && dense.ub[sz(k)] == s.ub[sz(k)]);
    }
    for (int k = 0; k < s.m; ++k) DOUBLES_EQUAL(dense.b[sz(k)], s.beq[sz(k)], 0.0);
  }
}

TEST(QpTextFormat, NonCmpcInstancesAreRefusedWithOneClearMessage) {
  CondensedDescription c1 = instance(1, 6, 6).qp;
  c1.kind = cmpc::ControllerKind::Contingency;
  c1.coupled = 2;
  c1.soft = false;
  const SparseQp base = expanded(c1);
  { CondensedDescription d; std::string e; CHECK_TEXT(recognise(base, d, &e), e.c_str()); }
  SparseQp s = base;
  s.P.push_back({0, 2, 0.5});
  refused(s, "P(0,2)");  // not a difference form
  s = base;
  for (Triplet& t : s.P)
    if (t.row == 3 && t.col == 3) t.value *= 1.5;
  refused(s, "P(3,3)");
  s = base;
  for (Triplet& t : s.P)
    if (t.row == 6 && t.col == 7) t.value *= 2.0;
  refused(s, "different costs");
  s = base;
  s.lb[7] -= 0.01;
  refused(s, "different boxes at slice 1");
  s = base;
  for (Triplet& t : s.Aeq)
    if (t.row == 0 && t.col == 6) t.value = 1.0;
  refused(s, "coupling row");
  s = base;
  for (Triplet& t : s.Aeq)
    if (t.row == 3 && t.col == 8) t.value *= 1.01;
  refused(s, "stability rows differ");
  s = base;
  for (Triplet& t : s.Aeq)
    if (t.row == 2 && t.col == 4) t.value = -t.value;
  refused(s, "positive weight");
  s = base;
  s.q[3] = 1.0;
  refused(s, "q[3]");
  s = base;
  s.ub[2] = INFINITY;
  refused(s, "ZMP boxes are finite");
  s = base;
  s.m = 2;
  s.beq.resize(2);
  s.Aeq.erase(std::remove_if(s.Aeq.begin(), s.Aeq.end(), [](const Triplet& t) { return t.row >= 2; }), s.Aeq.end());
  refused(s, "meq = 2");
  s = base;
  s.n = 11;  // odd: not two branches
  s.q.resize(11);
  s.lb.resize(11);
  s.ub.resize(11);
  s.P.erase(std::remove_if(s.P.begin(), s.P.end(), [](const Triplet& t) { return t.col >= 11; }), s.P.end());
  s.Aeq.erase(std::remove_if(s.Aeq.begin(), s.Aeq.end(), [](const Triplet& t) { return t.col >= 11; }), s.Aeq.end());
  refused(s, "two branches");
  s = base;
  s.beq[0] = 1e-3;
  refused(s, "coupling row");
  // Soft: a C1 with a single unbounded variable is neither form.
  CondensedDescription soft = c1;
  soft.soft = true;
  soft.rho = 1e3;
  s = expanded(soft);
  { CondensedDescription d; std::string e; CHECK_TEXT(recognise(s, d, &e), e.c_str()); check_same(soft, d); }
  s.lb[12] = 0.0;
  refused(s, "variable 12 has the bounds [0, inf]");
}

TEST(QpTextFormat, ParseErrorsNameTheLine) {
  SparseQp s = expanded(instance(2, 3, 3).qp);
  const std::string good = to_text({s});
  std::string err;
  CHECK_FALSE(parse("", &err).size());
  CHECK_TEXT(err.find("header") != std::string::npos, err.c_str());
  struct Case {
    const char* from;
    const char* to;
    const char* needle;
  };
  // Each case edits the good text once; the message must carry the line and the reason.
  const Case cases[] = {
      {"cmpc-qp 2", "cmpc-qp 3", "line 1: unsupported format version"},
      {"cmpc-qp 2", "qp 2", "line 1: expected the header"},
      {"\nq ", "\nq 1 ", "line "},
      {"\nP ", "\nQ ", "expected 'P <nnz>'"},
      {"\nlb ", "\nlb x", "is not a number"},
      {"\nend", "\nfin", "expected 'end'"},
      {"\nq -0 ", "\nq nan ", "not allowed"},
      {"\nlb ", "\nlb inf ", "not allowed"},
      {" meq ", " meq -", "meq must be"},
  };
  for (const Case& c : cases) {
    std::string text = good;
    const std::size_t at = text.find(c.from);
    CHECK(at != std::string::npos);
    text.replace(at, std::strlen(c.from), c.to);
    if (std::strcmp(c.to, "\nlb inf ") == 0) {  // keep the count: drop the value "inf" displaced
      const std::size_t v = at + std::strlen(c.to);
      text.erase(v, text.find_first_of(" \n", v) + 1 - v);
    }
    CHECK_FALSE_TEXT(parse(text, &err).size(), c.to);
    CHECK_TEXT(err.find(c.needle) != std::string::npos, (std::string(c.to) + " -> " + err).c_str());
    CHECK_TEXT(err.rfind("line ", 0) == 0, err.c_str());
  }
  // Line numbers are exact: the third line is "0 0 <v>" (P's first entry); make it lower-triangle,
  // which makes P neither an upper triangle nor symmetric (P(0,1) holds another value).
  std::string text = good;
  const std::size_t l3 = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);
  text.replace(l3 + 1, 3, "1 0");
  CHECK_FALSE(parse(text, &err).size());
  STRCMP_CONTAINS("line 4: P(1,0) differs from its mirror P(0,1)", err.c_str());
  // Duplicates, out-of-range indices and a truncated file.
  text = good;
  const std::size_t p = text.find("\nP ");
  const std::size_t first = text.find('\n', p + 1);
  const std::string entry = text.substr(first + 1, text.find('\n', first + 1) - first);
  std::string dup = text;
  dup.insert(first + 1, entry);
  const std::size_t nnz_at = dup.find("\nP ") + 3;
  const std::size_t nnz_end = dup.find('\n', nnz_at);
  dup.replace(nnz_at, nnz_end - nnz_at, std::to_string(s.P.size() + 1));
  CHECK_FALSE(parse(dup, &err).size());
  STRCMP_CONTAINS("duplicate entry P(0,0) (first on line 4)", err.c_str());
  text = good;
  text.replace(text.find("\n0 1 "), 5, "\n0 " + std::to_string(s.n) + " ");
  CHECK_FALSE(parse(text, &err).size());
  const std::string shape = "outside the " + std::to_string(s.n) + " x " + std::to_string(s.n) + " matrix";
  STRCMP_CONTAINS(shape.c_str(), err.c_str());
  CHECK_FALSE(parse(good.substr(0, good.size() / 2), &err).size());
  CHECK_TEXT(err.find("line ") == 0, err.c_str());
  // Blank lines are tolerated; a file of several instances reads them all.
  const std::string body = good.substr(good.find('\n') + 1, good.rfind("count ") - good.find('\n') - 1);
  const std::vector<SparseQp> two = parse("cmpc-qp 2\n" + body + "\n\n" + body + "count 2\n", &err);
  LONGS_EQUAL(2, two.size());
  // Version 2 ends with its count: a file cut at an instance boundary is refused.
  CHECK_FALSE(parse("cmpc-qp 2\n" + body, &err).size());
  STRCMP_CONTAINS("without its 'count' line", err.c_str());
}

TEST(QpTextFormat, GeneralKktAgreesWithTheDenseChecker) {
  // The tool's residual (on the sparse file problem) and the tests' (dense) are the same numbers.
  auto qp = std::make_unique<CondensedQp<double, 40>>();
  auto solver = std::make_unique<cmpc::DualActiveSetSolver<double, 40>>();
  int compared = 0;
  for (std::uint64_t i = 0; i < 60; ++i) {
    const FamilyInstance inst = instance(i);
    std::string err;
    CHECK(to_condensed(inst.qp, *qp, &err));
    if (solver->solve(*qp, cmpc::WarmStart::Cold).status != cmpc::SolveStatus::Optimal) continue;
    const ExpandedPoint pt = solver_test::point_of(*solver, *qp);
    const GeneralKkt g = general_kkt(expanded(inst.qp), pt.z, pt.lambda, pt.mu);
    const solver_test::Kkt d = solver_test::dense_kkt(solver_test::dense_expansion(*qp), pt.z, pt.lambda, pt.mu);
    const double scale = solver_test::gradient_scale(solver_test::dense_expansion(*qp), pt.z);
    DOUBLES_EQUAL(d.stationarity, g.stationarity, 1e-14 * scale);  // summation order only
    DOUBLES_EQUAL(d.primal, g.primal, 1e-15);
    DOUBLES_EQUAL(d.complementarity, g.complementarity, 1e-15);
    ++compared;
  }
  CHECK(compared > 30);
}
