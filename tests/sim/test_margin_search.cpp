// The margin search of contract section 9 on stub pass/fail functions: the margin is the largest
// grid value below the first failing one, whatever happens after it.
#include <vector>

#include "cmpc_sim/margins.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;

TEST_GROUP(MarginSearch) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

TEST(MarginSearch, GridFromRangeIncludesItsUpperLimitAndPrintsCleanSteps) {
  const MarginGrid g = MarginGrid::from_range(0.01, 0.01, 3.0);
  LONGS_EQUAL(300, g.count);
  DOUBLES_EQUAL(0.01, g.value(0), 0.0);
  DOUBLES_EQUAL(0.07, g.value(6), 0.0);  // not 0.069999999999999993
  DOUBLES_EQUAL(3.0, g.value(299), 0.0);
  LONGS_EQUAL(796, MarginGrid::from_range(0.05, 0.01, 8.0).count);
}

TEST(MarginSearch, MarginIsTheValueBeforeTheFirstFailure) {
  const MarginGrid g = MarginGrid::from_range(0.01, 0.01, 1.0);
  std::vector<double> asked;
  const auto r = search_margin(g, [&](double v) {
    asked.push_back(v);
    return RunOutcome{v < 0.235, 0.77};
  });
  CHECK(r.margin.has_value());
  DOUBLES_EQUAL(0.23, *r.margin, 0.0);
  DOUBLES_EQUAL(0.24, *r.first_fail, 0.0);
  DOUBLES_EQUAL(0.77, r.first_fail_time, 0.0);
  LONGS_EQUAL(23, r.first_fail_index);
  LONGS_EQUAL(24, r.runs);
  LONGS_EQUAL(24, static_cast<long>(asked.size()));  // stops at the first failure
  DOUBLES_EQUAL(0.01, asked.front(), 0.0);
}

TEST(MarginSearch, AFailureFollowedByPassesStillEndsTheSearch) {
  // Not monotonic: 0.05 fails, 0.06.. pass again. The first failure decides.
  const MarginGrid g = MarginGrid::from_range(0.01, 0.01, 0.2);
  const auto r = search_margin(g, [](double v) { return RunOutcome{v < 0.045 || v > 0.055, 0.1}; });
  DOUBLES_EQUAL(0.04, *r.margin, 0.0);
  DOUBLES_EQUAL(0.05, *r.first_fail, 0.0);
}

TEST(MarginSearch, FirstGridValueFailingLeavesTheMarginEmpty) {
  const MarginGrid g = MarginGrid::from_range(0.05, 0.01, 8.0);
  const auto r = search_margin(g, [](double) { return RunOutcome{false, 0.0}; });
  CHECK_FALSE(r.margin.has_value());
  DOUBLES_EQUAL(0.05, *r.first_fail, 0.0);
  LONGS_EQUAL(0, r.first_fail_index);
  LONGS_EQUAL(1, r.runs);
}

TEST(MarginSearch, LastGridValueFailingGivesTheOneBefore) {
  const MarginGrid g = MarginGrid::from_range(0.01, 0.01, 0.1);
  const auto r = search_margin(g, [](double v) { return RunOutcome{v < 0.095, 1.0}; });
  DOUBLES_EQUAL(0.09, *r.margin, 0.0);
  DOUBLES_EQUAL(0.1, *r.first_fail, 0.0);
  LONGS_EQUAL(10, r.runs);
}

TEST(MarginSearch, NoFailureWithinTheGridIsReportedAsSuch) {
  const MarginGrid g = MarginGrid::from_range(0.01, 0.01, 0.5);
  const auto r = search_margin(g, [](double) { return RunOutcome{true, 0.0}; });
  CHECK(r.no_failure_in_grid());
  CHECK_FALSE(r.first_fail.has_value());
  DOUBLES_EQUAL(0.5, *r.margin, 0.0);
  LONGS_EQUAL(50, r.runs);
}

TEST(MarginSearch, ParallelForRunsEveryTaskOnceAndRethrows) {
  std::vector<int> hits(57, 0);
  parallel_for(57, 2, [&](int i) { hits[static_cast<std::size_t>(i)] += 1; });
  for (int h : hits) LONGS_EQUAL(1, h);
  bool threw = false;
  try {
    parallel_for(10, 2, [](int i) {
      if (i == 3) throw std::runtime_error("task 3");
    });
  } catch (const std::runtime_error&) {
    threw = true;
  }
  CHECK(threw);
}
