// Every bad parameter is rejected with its own Status, from a configuration that is otherwise
// valid (so the status names the one thing that is wrong), in double and float; a failed configure
// leaves the controller unconfigured. CondensedQp::validate() catches every broken invariant of a
// QP description, including a coupling longer than the horizon, which ContingencyMpc rules out at
// compile time (see compile_fail_contingency_length.cpp).
#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "cmpc/mpc_formulation.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using cmpc::Status;

template <typename T>
struct Config {
  cmpc::AxisControllerParams<T> params = cmpc_test::paper_params_x<T>();
  cmpc::GaitParams<T> gait{};
};

template <typename T>
using Mutation = std::function<void(Config<T>&)>;

template <typename T>
T nan() {
  return std::numeric_limits<T>::quiet_NaN();
}
template <typename T>
T inf() {
  return std::numeric_limits<T>::infinity();
}

template <typename Formulation, typename T>
void expect_configure(Status want, const Mutation<T>& mutate, const char* what) {
  Config<T> config;
  Formulation f;
  // First a good configure, so the test also shows that a bad one revokes it.
  CHECK_TEXT(f.configure(config.params, config.gait, cmpc::Axis::X) == Status::Ok, what);
  mutate(config);
  const Status got = f.configure(config.params, config.gait, cmpc::Axis::X);
  CHECK_EQUAL_TEXT(std::string(cmpc::to_string(want)), std::string(cmpc::to_string(got)), what);
  CHECK_TEXT(!f.configured(), what);
  cmpc::CondensedQp<T, 100> qp;
  cmpc::TickTerms<T> terms;
  CHECK_TEXT(f.assemble(0, cmpc::AxisMeasurement<T>{}, T(0), qp, terms) == Status::NotConfigured, what);
}

template <typename Formulation, typename T>
void check_configure_rejections() {
  struct Case {
    Status want;
    Mutation<T> mutate;
    const char* what;
  };
  const Case cases[] = {
      {Status::InvalidModel, [](Config<T>& c) { c.params.model.l = T(0); }, "l = 0"},
      {Status::InvalidModel, [](Config<T>& c) { c.params.model.l = T(-0.26); }, "l < 0"},
      {Status::InvalidModel, [](Config<T>& c) { c.params.model.l = nan<T>(); }, "l NaN"},
      {Status::InvalidModel, [](Config<T>& c) { c.params.model.l = inf<T>(); }, "l inf"},
      {Status::InvalidModel, [](Config<T>& c) { c.params.model.g = T(0); }, "g = 0"},
      {Status::InvalidModel, [](Config<T>& c) { c.params.model.g = T(-9.81); }, "g < 0"},
      {Status::InvalidModel, [](Config<T>& c) { c.params.model.g = nan<T>(); }, "g NaN"},
      {Status::InvalidHorizon, [](Config<T>& c) { c.params.horizon_time = T(0); }, "T_c = 0"},
      {Status::InvalidHorizon, [](Config<T>& c) { c.params.horizon_time = T(-1); }, "T_c < 0"},
      {Status::InvalidHorizon, [](Config<T>& c) { c.params.horizon_time = nan<T>(); }, "T_c NaN"},
      {Status::InvalidHorizon, [](Config<T>& c) { c.params.horizon_time = inf<T>(); }, "T_c inf"},
      {Status::InvalidBounds, [](Config<T>& c) { c.params.bounds.j_min = T(0); }, "j_min = 0"},
      {Status::InvalidBounds, [](Config<T>& c) { c.params.bounds.j_min = T(1); }, "j_min > 0"},
      {Status::InvalidBounds, [](Config<T>& c) { c.params.bounds.j_max = T(0); }, "j_max = 0"},
      {Status::InvalidBounds, [](Config<T>& c) { c.params.bounds.j_max = T(-1); }, "j_max < 0"},
      {Status::InvalidBounds, [](Config<T>& c) { c.params.bounds.j_max = nan<T>(); }, "j_max NaN"},
      {Status::InvalidBounds, [](Config<T>& c) { c.params.bounds.a_min = T(0.05); }, "a_min > a_max"},
      {Status::InvalidBounds, [](Config<T>& c) { c.params.bounds.a_max = nan<T>(); }, "a_max NaN"},
      {Status::InvalidBounds, [](Config<T>& c) { c.params.bounds.a_min = -inf<T>(); }, "a_min -inf"},
      {Status::InvalidWeight, [](Config<T>& c) { c.params.w_prev = T(-1e-3); }, "w_prev < 0"},
      {Status::InvalidWeight, [](Config<T>& c) { c.params.w_prev = nan<T>(); }, "w_prev NaN"},
      {Status::InvalidWeight, [](Config<T>& c) { c.params.rho_scale = T(0); }, "rho_scale = 0"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.d_x = T(0); }, "d_x = 0"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.d_y = T(-0.02); }, "d_y < 0"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.d_x = nan<T>(); }, "d_x NaN"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.steps = 0; }, "steps = 0"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.steps = -3; }, "steps < 0"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.T_ss = T(0); }, "T_ss = 0"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.T_ds = T(-0.05); }, "T_ds < 0"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.T_init = T(-0.25); }, "T_init < 0"},
      {Status::InvalidGait, [](Config<T>& c) { c.gait.s_x = inf<T>(); }, "s_x inf"},
  };
  for (const Case& c : cases) expect_configure<Formulation, T>(c.want, c.mutate, c.what);
  // Limits that are allowed: equal acceleration bounds, no double stance, no initial stance.
  const Mutation<T> allowed[] = {
      [](Config<T>& c) { c.params.bounds.a_min = c.params.bounds.a_max; },
      [](Config<T>& c) { c.gait.T_ds = T(0); },
      [](Config<T>& c) { c.gait.T_init = T(0); },
      [](Config<T>& c) { c.params.w_prev = T(0); },
  };
  for (const Mutation<T>& mutate : allowed) {
    Config<T> config;
    mutate(config);
    Formulation f;
    CHECK(f.configure(config.params, config.gait, cmpc::Axis::Y) == Status::Ok);
  }
}

template <typename Formulation, typename T>
void check_tick_inputs() {
  Formulation f;
  cmpc::CondensedQp<T, 100> qp;
  cmpc::TickTerms<T> terms;
  CHECK(f.assemble(0, cmpc::AxisMeasurement<T>{}, T(0), qp, terms) == Status::NotConfigured);
  const Config<T> config;
  CHECK(f.configure(config.params, config.gait, cmpc::Axis::X) == Status::Ok);
  CHECK(f.assemble(0, cmpc::AxisMeasurement<T>{}, T(0), qp, terms) == Status::Ok);
  for (T bad : {nan<T>(), inf<T>(), -inf<T>()}) {
    for (int field = 0; field < 4; ++field) {
      cmpc::AxisMeasurement<T> m;
      T z_prev = T(0);
      if (field == 0) m.com = bad;
      if (field == 1) m.com_vel = bad;
      if (field == 2) m.surface_acc = bad;
      if (field == 3) z_prev = bad;
      const std::string what = "field " + std::to_string(field);
      CHECK_TEXT(f.assemble(3, m, z_prev, qp, terms) == Status::NonFiniteInput, what.c_str());
    }
  }
  // A tick before t = 0 does not exist.
  CHECK(f.assemble(-1, cmpc::AxisMeasurement<T>{}, T(0), qp, terms) == Status::InvalidHorizon);
}

}  // namespace

TEST_GROUP(BadParametersRejected){};

TEST(BadParametersRejected, ConfigureNamesTheBadParameterDouble) {
  check_configure_rejections<cmpc::ContingencyMpc<double, 100, 1>, double>();
  check_configure_rejections<cmpc::RegularMpc<double, 100>, double>();
}

TEST(BadParametersRejected, ConfigureNamesTheBadParameterFloat) {
  check_configure_rejections<cmpc::ContingencyMpc<float, 100, 1>, float>();
  check_configure_rejections<cmpc::RegularMpc<float, 100>, float>();
}

TEST(BadParametersRejected, TickRejectsNonFiniteInputsAndMissingConfigureDouble) {
  check_tick_inputs<cmpc::ContingencyMpc<double, 100, 1>, double>();
  check_tick_inputs<cmpc::RegularMpc<double, 100>, double>();
}

TEST(BadParametersRejected, TickRejectsNonFiniteInputsAndMissingConfigureFloat) {
  check_tick_inputs<cmpc::ContingencyMpc<float, 100, 1>, float>();
  check_tick_inputs<cmpc::RegularMpc<float, 100>, float>();
}

TEST(BadParametersRejected, LayersRejectTheirOwnParameters) {
  cmpc::LipModel<double> lip;
  CHECK(lip.configure(cmpc::LipParams<double>{9.81, 0.0}) == Status::InvalidModel);
  CHECK(lip.configure(cmpc::LipParams<double>{9.81, 0.26}) == Status::Ok);
  cmpc::ZmpRegionPlan<double> plan;
  cmpc::GaitParams<double> gait;
  gait.steps = 0;
  CHECK(plan.configure(gait) == Status::InvalidGait);
  CHECK_FALSE(plan.configured());
  cmpc::DisturbanceBounds<double> bounds;
  bounds.a_min = 1;
  bounds.a_max = -1;
  CHECK(cmpc::validate(bounds) == Status::InvalidBounds);
}

// Each invariant of the QP description, broken one at a time from an assembled (valid) QP.
template <typename T>
void check_validate() {
  cmpc::ContingencyMpc<T, 100, 1> c1;
  CHECK(c1.configure(cmpc_test::paper_params_x<T>(), cmpc::GaitParams<T>{}, cmpc::Axis::X) == Status::Ok);
  cmpc::CondensedQp<T, 100> good;
  cmpc::TickTerms<T> terms;
  CHECK(c1.assemble(0, cmpc::AxisMeasurement<T>{}, T(0), good, terms) == Status::Ok);
  CHECK(good.validate() == Status::Ok);
  using Qp = cmpc::CondensedQp<T, 100>;
  struct Case {
    std::function<void(Qp&)> mutate;
    const char* what;
  };
  const Case cases[] = {
      {[](Qp& q) { q.horizon = 0; }, "horizon 0"},
      {[](Qp& q) { q.horizon = 101; }, "horizon > capacity"},
      {[](Qp& q) { q.coupled = 0; }, "coupled 0"},
      {[](Qp& q) { q.coupled = 101; }, "coupled > horizon (capacity)"},
      {[](Qp& q) { q.horizon = 10; q.coupled = 11; }, "coupled > horizon"},
      {[](Qp& q) { q.diff_weight = T(0); }, "diff_weight 0"},
      {[](Qp& q) { q.diff_weight = nan<T>(); }, "diff_weight NaN"},
      {[](Qp& q) { q.h0 = T(-1); }, "h0 < 0"},
      {[](Qp& q) { q.q0 = inf<T>(); }, "q0 inf"},
      {[](Qp& q) { q.rhs[1] = nan<T>(); }, "rhs_l NaN"},
      {[](Qp& q) { q.A(57) = T(0); }, "A_i = 0"},
      {[](Qp& q) { q.A(99) = -q.A(99); }, "A_i < 0"},
      {[](Qp& q) { q.A(3) = nan<T>(); }, "A_i NaN"},
      {[](Qp& q) { q.lb(20) = q.ub(20) + T(1e-3); }, "lb > ub"},
      {[](Qp& q) { q.ub(0) = inf<T>(); }, "ub inf"},
      {[](Qp& q) { q.lb(42) = -inf<T>(); }, "lb -inf"},
      {[](Qp& q) { q.soft = true; q.rho = T(0); }, "soft with rho 0"},
      {[](Qp& q) { q.soft = true; q.rho = nan<T>(); }, "soft with rho NaN"},
  };
  for (const Case& c : cases) {
    Qp q = good;
    c.mutate(q);
    CHECK_TEXT(q.validate() == Status::InvalidProblem, c.what);
  }
  // Entries past the runtime horizon are not part of the problem; C2 ignores coupled and rhs_l.
  Qp shorter = good;
  shorter.horizon = 10;
  shorter.coupled = 10;
  shorter.lb(50) = T(1);
  shorter.ub(50) = T(-1);
  CHECK(shorter.validate() == Status::Ok);
  Qp regular = good;
  regular.kind = cmpc::ControllerKind::Regular;
  regular.coupled = 0;
  regular.rhs[1] = nan<T>();
  CHECK(regular.validate() == Status::Ok);
}

TEST(BadParametersRejected, QpValidateCatchesEveryBrokenInvariantDouble) { check_validate<double>(); }
TEST(BadParametersRejected, QpValidateCatchesEveryBrokenInvariantFloat) { check_validate<float>(); }
