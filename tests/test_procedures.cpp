// The laboratory procedures of an FDEM run on their own (app/fdem/procedures.hpp), without a run:
// the staged confinement's ramp, its pauses (quasi-static rule, transport), the onset that ends
// the first ramp, the holds and the next levels, the collapse after 10 hold times, and the bounds
// on the time it still needs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "app/fdem/procedures.hpp"

using namespace breakout;

namespace {

// A TWC-like schedule in round numbers: P = 1 MPa (lambda = confinement in MPa), the ramp at
// 1 MPa per second, a hold of 0.1 s, stages +10 % up to 2 MPa, ramp until the onset.
StagedLoadingRules Rules() {
  StagedLoadingRules r;
  r.confinement = 1e6;
  r.first = 0;
  r.last = 2e6;
  r.increase = 0.1;
  r.kineticRatio = 1e-3;
  r.transportPause = true;
  r.hold = 0.1;
  r.rate = 1.0;
  return r;
}

constexpr double kDt = 1e-3;  // time between checks [s]

// Checks from t to t + n kDt, at rest (K = 0) with no fragment; returns the stage changes seen.
int Advance(StagedLoading& s, double& t, int n, bool& collapse, std::size_t released = 0, std::size_t loose = 0,
            double K = 0, double W = 1) {
  int changes = 0;
  for (int i = 0; i < n; ++i) {
    t += kDt;
    changes += s.check(t, kDt, released, loose, K, W, collapse);
  }
  return changes;
}

}  // namespace

TEST(StagedLoading, RulesFromTheOptionsFollowTheTransitTime) {
  MechanicsOptions m;
  m.problem.confinement = 5e6;
  m.stageMax = 11.5e6, m.stageIncrease = 0.1;
  const double transit = 2e-5;
  const StagedLoadingRules r = StagedLoadingRules::From(m, transit);
  EXPECT_DOUBLE_EQ(r.hold, 20 * transit);                    // 20 transits
  EXPECT_DOUBLE_EQ(r.rate, 0.1 * 11.5e6 / (10 * transit) / 5e6);  // increase x last per 10 transits, in lambda
  m.stageHold = 3e-3, m.stageRate = 6.39e8;
  const StagedLoadingRules given = StagedLoadingRules::From(m, transit);
  EXPECT_DOUBLE_EQ(given.hold, 3e-3);
  EXPECT_DOUBLE_EQ(given.rate, 6.39e8 / 5e6);
}

TEST(StagedLoading, RampsAtItsRateAndPausesWhileTheRockIsNotQuasiStatic) {
  StagedLoading s;
  s.rules = Rules();
  double t = 0;
  bool collapse = false;
  EXPECT_EQ(Advance(s, t, 500, collapse), 0);
  EXPECT_NEAR(s.lambda, 0.5, 1e-12);  // 1 MPa/s for 0.5 s
  EXPECT_TRUE(s.ramping());
  // E_k/E_s = 1e-2 > 1e-3: the ramp waits.
  Advance(s, t, 100, collapse, 0, 0, /*K=*/1e-2, /*W=*/1);
  EXPECT_NEAR(s.lambda, 0.5, 1e-12);
  // At the ratio itself it goes on.
  Advance(s, t, 100, collapse, 0, 0, 1e-3, 1);
  EXPECT_NEAR(s.lambda, 0.6, 1e-12);
  EXPECT_FALSE(collapse);
}

TEST(StagedLoading, TheTransportPauseWaitsForAtMostOneHoldFromTheLatestRelease) {
  StagedLoading s;
  s.rules = Rules();
  double t = 0;
  bool collapse = false;
  Advance(s, t, 300, collapse);
  const double before = s.lambda;
  // A fragment comes loose at t = 0.301 s and stays loose: the ramp waits one hold (0.1 s) ...
  Advance(s, t, 99, collapse, /*released=*/1, /*loose=*/1);
  EXPECT_NEAR(s.lambda, before, 1e-12);
  // ... and then goes on though the fragment is still loose (caught on its way).
  Advance(s, t, 51, collapse, 1, 1);
  EXPECT_GT(s.lambda, before + 0.04);
  // A second release restarts the clock.
  const double again = s.lambda;
  Advance(s, t, 50, collapse, 2, 2);
  EXPECT_NEAR(s.lambda, again, 1e-12);
  // Once produced (released 2, none loose) the ramp resumes at once.
  Advance(s, t, 10, collapse, 2, 0);
  EXPECT_NEAR(s.lambda, again + 10 * kDt, 1e-12);
  // Without the rule a loose fragment does not pause the ramp.
  StagedLoading plain;
  plain.rules = Rules();
  plain.rules.transportPause = false;
  double t2 = 0;
  Advance(plain, t2, 100, collapse, 1, 1);
  EXPECT_NEAR(plain.lambda, 0.1, 1e-12);
}

TEST(StagedLoading, TheOnsetEndsTheFirstRampThenHoldsRaiseTheLevelByTheIncrease) {
  StagedLoading s;
  s.rules = Rules();
  double t = 0;
  bool collapse = false;
  Advance(s, t, 800, collapse);
  // The first removal at 0.8 MPa: the first level is set there and the hold begins.
  t += kDt;
  s.lastRemoval = t;
  EXPECT_TRUE(s.check(t, kDt, 1, 0, 0, 1, collapse));
  EXPECT_TRUE(s.holding);
  EXPECT_NEAR(s.target, s.lambda * 1e6, 1e-6);
  const double first = s.target;
  // A removal half-way through the hold extends it: one hold from the latest removal.
  Advance(s, t, 50, collapse, 1);
  s.lastRemoval = t;
  int checks = 0;
  while (s.holding && checks < 1000) checks += 1, Advance(s, t, 1, collapse, 1);
  EXPECT_NEAR(checks * kDt, s.rules.hold, 1.5 * kDt);  // the hold is over: ramp to the next level
  EXPECT_EQ(s.stage, 1);
  EXPECT_NEAR(s.target, 1.1 * first, 1e-6);
  // The ramp reaches it (0.0801 MPa at 1 MPa/s) and holds.
  Advance(s, t, 90, collapse, 1);
  EXPECT_TRUE(s.holding);
  EXPECT_NEAR(s.lambda, 1.1 * first / 1e6, 1e-12);
  EXPECT_FALSE(collapse);
}

TEST(StagedLoading, TheLastLevelEndsTheScheduleAndEndlessProductionIsACollapse) {
  // From a given first level of 1.9 MPa: one more stage, clamped to the last level 2 MPa.
  StagedLoading s;
  s.rules = Rules();
  s.rules.first = 1.9e6;
  double t = 0;
  bool collapse = false;
  Advance(s, t, 1901, collapse);
  EXPECT_TRUE(s.holding);
  Advance(s, t, 101, collapse);
  EXPECT_EQ(s.stage, 1);
  EXPECT_DOUBLE_EQ(s.target, 2e6);  // min(1.9 x 1.1, 2) MPa
  Advance(s, t, 250, collapse);  // the ramp (0.1 s) and the hold (0.1 s)
  EXPECT_TRUE(s.done);
  EXPECT_FALSE(collapse);

  // A hold during which something is removed at every check never ends; after 10 hold times
  // production has not stopped: a collapse.
  StagedLoading c;
  c.rules = Rules();
  double tc = 0;
  Advance(c, tc, 500, collapse);
  tc += kDt;
  c.lastRemoval = tc;
  c.check(tc, kDt, 1, 0, 0, 1, collapse);
  ASSERT_TRUE(c.holding);
  int checks = 0;
  while (!collapse && checks < 2000) {
    tc += kDt;
    c.lastRemoval = tc;
    c.check(tc, kDt, 1, 0, 0, 1, collapse);
    ++checks;
  }
  EXPECT_TRUE(collapse);
  EXPECT_NEAR(checks * kDt, 10 * c.rules.hold, 2 * kDt);
}

TEST(StagedLoading, TimeLeftBoundsTheSchedule) {
  StagedLoading s;
  s.rules = Rules();
  double least, most;
  int stagesLeft;
  double t = 0;
  bool collapse = false;
  Advance(s, t, 1, collapse);
  s.timeLeft(t, false, least, most, stagesLeft);
  // Before the onset: the ramp to the last level (2 - 0.001 MPa at 1 MPa/s) and at least one hold.
  EXPECT_NEAR(least, 1.999 + 0.1, 1e-9);
  EXPECT_GT(most, least);
  EXPECT_EQ(stagesLeft, 0);
  // After the onset at 1.001 MPa the stages are known: 1.1011, 1.2112, ..., 1.9507 and 2 MPa, 8
  // after this one. At the hold's start: the ramps, this hold, and each stage's hold (1 to 10).
  Advance(s, t, 999, collapse);
  t += kDt;
  s.lastRemoval = t;
  s.check(t, kDt, 1, 0, 0, 1, collapse);
  ASSERT_TRUE(s.holding);
  s.timeLeft(t, false, least, most, stagesLeft);
  EXPECT_EQ(stagesLeft, 8);
  EXPECT_NEAR(least, (2 - s.lambda) + 0.1 + 8 * 0.1, 1e-9);
  EXPECT_NEAR(most, (2 - s.lambda) + 1.0 + 8 * 1.0, 1e-9);
  // Done or collapsed: nothing left.
  s.timeLeft(t, true, least, most, stagesLeft);
  EXPECT_EQ(least, 0);
  EXPECT_EQ(most, 0);
}

// The platens' meter on a given force field: two platens of a UCS-like specimen 0.1 m wide, the
// top one moving down (-y) and the bottom one up; the reaction of a platen is minus the sum of
// the forces on its nodes, its stress is compressive positive over its width.
TEST(PlatenMeter, ReactionsStressesPeaksAndTheirMean) {
  std::vector<FdemPlaten> platens(2);
  platens[0].label = "top", platens[0].component = 1, platens[0].velocity = -0.01, platens[0].width = 0.1;
  platens[0].nodes = {0, 1};
  platens[1].label = "bottom", platens[1].component = 1, platens[1].velocity = 0.01, platens[1].width = 0.1;
  platens[1].nodes = {2, 3};
  PlatenMeter meter;
  meter.platens = &platens;
  // The rock pushes up on the top platen's nodes (+y) and down on the bottom's: compression.
  std::vector<double> f = {0, 3e5, 0, 2e5, 0, -2e5, 0, -2e5};
  std::string csv;
  meter.measure(f.data(), 10, 1e-3, &csv);
  ASSERT_EQ(meter.peakStress.size(), 2u);
  EXPECT_DOUBLE_EQ(meter.peakStress[0], 5e6);  // reaction -5e5 N/m, the platen moves down
  EXPECT_DOUBLE_EQ(meter.peakStress[1], 4e6);
  EXPECT_DOUBLE_EQ(meter.peakForce[0], 5e5);
  EXPECT_DOUBLE_EQ(meter.peakMeanStress, 4.5e6);
  // A stress wave unloads the top while it loads the bottom: each peak keeps its own maximum, the
  // mean's peak is that of the mean at one time.
  f = {0, 1e5, 0, 1e5, 0, -3e5, 0, -3e5};
  meter.measure(f.data(), 20, 2e-3, &csv);
  EXPECT_DOUBLE_EQ(meter.peakStress[0], 5e6);
  EXPECT_DOUBLE_EQ(meter.peakStress[1], 6e6);
  EXPECT_DOUBLE_EQ(meter.peakMeanStress, 4.5e6);  // (2 + 6) / 2 = 4 < 4.5
  // The CSV: a header, then one row per platen and call (time, step, label, displacement v t,
  // reaction, stress).
  EXPECT_EQ(csv.rfind("t_s,step,label,displacement_m,reaction_N_per_m,stress_Pa\n", 0), 0u);
  EXPECT_NE(csv.find("0.001,10,top,-1e-05,-500000,5000000\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("0.002,20,bottom,2e-05,600000,6000000\n"), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  // No platens: nothing measured, nothing written.
  PlatenMeter none;
  std::string empty;
  none.measure(f.data(), 1, 0.0, &empty);
  EXPECT_TRUE(empty.empty());
  EXPECT_TRUE(none.peakStress.empty());
}
