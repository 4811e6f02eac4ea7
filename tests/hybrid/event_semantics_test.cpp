// Event semantics 3–6 (issue #2): direction filtering, re-arming after resets, simultaneous
// crossings, two crossings inside one step and tangent roots — on every back end.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_support.hpp"

namespace stride::testing {
namespace {

using hybrid::Crossing;
using hybrid::Guard;
using hybrid::VecOut;
using hybrid::VecRef;

class EventSemantics : public ::testing::TestWithParam<BackendCase> {};

// x(t) = sin t (ẋ = cos t); a guard g = x crosses falling at π, 3π and rising at 2π.
std::vector<double> sine_events(const BackendCase& c, Crossing direction) {
  Guard g;
  g.name = "zero";
  g.function = [](double, VecRef x) { return x[0]; };
  g.direction = direction;
  auto sys = one_mode(1, [](double t, VecRef, VecOut dx) { dx[0] = std::cos(t); }, {g});
  hybrid::Simulator sim(sys, options_for(c));
  const auto r = sim.run(0, 0.0, hybrid::Vector::Zero(1), 3.5 * std::numbers::pi);
  EXPECT_TRUE(r.status.ok()) << r.status.message;
  std::vector<double> times;
  for (const auto& e : r.trajectory.events) times.push_back(e.time);
  return times;
}

TEST_P(EventSemantics, DirectionFilteringFallingOnly) {
  const auto t = sine_events(GetParam(), Crossing::kFalling);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(t[0], std::numbers::pi, 1e-8);
  EXPECT_NEAR(t[1], 3 * std::numbers::pi, 1e-8);
}

TEST_P(EventSemantics, DirectionFilteringRisingOnly) {
  const auto t = sine_events(GetParam(), Crossing::kRising);
  ASSERT_EQ(t.size(), 1u);  // the start at x = 0 (rising) is not an event
  EXPECT_NEAR(t[0], 2 * std::numbers::pi, 1e-8);
}

TEST_P(EventSemantics, DirectionEitherFiresBoth) {
  const auto t = sine_events(GetParam(), Crossing::kEither);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[1], 2 * std::numbers::pi, 1e-8);
}

// A ball thrown up from the floor: the reset leaves g = x at `offset` with the ball moving up
// at v⁺; no spurious event, and the next genuine impact is at t1 + 2 v⁺ / g.
struct RearmCase {
  double offset;
  Crossing direction;
};

void check_rearm(const BackendCase& c, RearmCase rc) {
  static constexpr double g = 9.81;
  static constexpr double v_up = 3.0;
  Guard floor;
  floor.name = "floor";
  floor.function = [](double, VecRef x) { return x[0]; };
  floor.direction = rc.direction;
  floor.reset = [rc](double, VecRef) {
    hybrid::Vector xp(2);
    xp << rc.offset, v_up;
    return xp;
  };
  auto sys = one_mode(2, [](double, VecRef x, VecOut dx) { dx << x[1], -g; }, {floor});
  hybrid::Simulator sim(sys, options_for(c, 1e-12, 1e-14));
  const double t1 = std::sqrt(2.0 / g);
  const double t2 = t1 + 2.0 * v_up / g;
  const auto r = sim.run(0, 0.0, (hybrid::Vector(2) << 1.0, 0.0).finished(), t2 + 0.5 * (2.0 * v_up / g));
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  // Either direction would also see the ball leave the floor (rising) if re-arming were broken.
  ASSERT_EQ(r.trajectory.events.size(), 2u) << "offset " << rc.offset;
  EXPECT_NEAR(r.trajectory.events[0].time, t1, 1e-10);
  EXPECT_NEAR(r.trajectory.events[1].time, t2, 1e-10);
}

TEST_P(EventSemantics, RearmAfterResetExactlyZero) { check_rearm(GetParam(), {0.0, Crossing::kEither}); }
TEST_P(EventSemantics, RearmAfterResetSlightlyBelow) { check_rearm(GetParam(), {-1e-16, Crossing::kEither}); }
TEST_P(EventSemantics, RearmAfterResetSlightlyAbove) { check_rearm(GetParam(), {1e-16, Crossing::kEither}); }
TEST_P(EventSemantics, RearmFallingGuardSlightlyBelow) {
  check_rearm(GetParam(), {-1e-16, Crossing::kFalling});
}

// ẋ = −1 from x = 1: two terminal guards; returns the event.
hybrid::EventRecord simultaneous(const BackendCase& c, double shift, int priority_a, int priority_b) {
  Guard a;
  a.name = "a";
  a.function = [](double, VecRef x) { return x[0] - 0.5; };
  a.direction = Crossing::kFalling;
  a.priority = priority_a;
  a.terminal = true;
  Guard b = a;
  b.name = "b";
  b.function = [shift](double, VecRef x) { return x[0] - 0.5 + shift; };
  b.priority = priority_b;
  auto sys = one_mode(1, [](double, VecRef, VecOut dx) { dx[0] = -1.0; }, {a, b});
  hybrid::Simulator sim(sys, options_for(c));
  const auto r = sim.run(0, 0.0, hybrid::Vector::Ones(1), 2.0);
  EXPECT_EQ(r.status.reason, hybrid::StopReason::kTerminalEvent);
  EXPECT_EQ(r.trajectory.events.size(), 1u);
  return r.trajectory.events.empty() ? hybrid::EventRecord{} : r.trajectory.events[0];
}

TEST_P(EventSemantics, IdenticalGuardsBothReportedLowerIndexWinsOnTie) {
  const auto e = simultaneous(GetParam(), 0.0, 0, 0);
  EXPECT_EQ(e.crossing_guards, (std::vector<int>{0, 1}));
  EXPECT_EQ(e.guard, 0);
  EXPECT_NEAR(e.time, 0.5, 1e-12);
}

TEST_P(EventSemantics, IdenticalGuardsHigherPriorityWins) {
  const auto e = simultaneous(GetParam(), 0.0, 0, 5);
  EXPECT_EQ(e.crossing_guards, (std::vector<int>{1, 0}));
  EXPECT_EQ(e.guard, 1);
  EXPECT_EQ(e.guard_name, "b");
}

TEST_P(EventSemantics, GuardsCrossingPicosecondApartAreSimultaneous) {
  // b crosses 1e-12 s after a.
  const auto first = simultaneous(GetParam(), 1e-12, 0, 0);
  ASSERT_EQ(first.crossing_guards.size(), 2u);
  EXPECT_EQ(first.guard, 0);
  // With b preferred, b is taken although it crosses later (deterministic choice).
  const auto second = simultaneous(GetParam(), 1e-12, 0, 1);
  ASSERT_EQ(second.crossing_guards.size(), 2u);
  EXPECT_EQ(second.guard, 1);
  // Determinism: the same run gives the same event.
  const auto again = simultaneous(GetParam(), 1e-12, 0, 1);
  EXPECT_EQ(again.time, second.time);
  EXPECT_EQ(again.crossing_guards, second.crossing_guards);
}

// g = (t − a)(t − b) with b − a = 1e-3 on a trivial flow: the integrator's steps grow far
// beyond b − a, so both sign changes fall in one step and cancel — the documented
// limitation. A maximum step below b − a finds both.
std::vector<double> double_root_events(const BackendCase& c, double max_step) {
  Guard g;
  g.name = "pair";
  g.function = [](double t, VecRef) { return (t - 5.0) * (t - 5.001); };
  auto sys = one_mode(1, [](double, VecRef, VecOut dx) { dx[0] = 0.0; }, {g});
  auto opts = options_for(c);
  opts.max_step = max_step;
  hybrid::Simulator sim(sys, opts);
  const auto r = sim.run(0, 0.0, hybrid::Vector::Zero(1), 10.0);
  EXPECT_TRUE(r.status.ok()) << r.status.message;
  std::vector<double> t;
  for (const auto& e : r.trajectory.events) t.push_back(e.time);
  return t;
}

TEST_P(EventSemantics, TwoCrossingsInOneStepFoundWithMaxStep) {
  const auto t = double_root_events(GetParam(), 4e-4);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(t[0], 5.0, 1e-9);
  EXPECT_NEAR(t[1], 5.001, 1e-9);
}

TEST_P(EventSemantics, TwoCrossingsInOneStepMissedWithoutMaxStepDocumented) {
  EXPECT_TRUE(double_root_events(GetParam(), 0.0).empty());
}

// A tangent (double) root g = (t − 1)² never changes sign: not detected (documented).
TEST_P(EventSemantics, TangentRootIsNotDetectedDocumented) {
  Guard g;
  g.name = "tangent";
  g.function = [](double t, VecRef) { return (t - 1.0) * (t - 1.0); };
  auto sys = one_mode(1, [](double, VecRef, VecOut dx) { dx[0] = 1.0; }, {g});
  auto opts = options_for(GetParam());
  opts.max_step = 1e-3;
  hybrid::Simulator sim(sys, opts);
  const auto r = sim.run(0, 0.0, hybrid::Vector::Zero(1), 2.0);
  EXPECT_TRUE(r.status.ok());
  EXPECT_TRUE(r.trajectory.events.empty());
}

// Constraint guards (Guard::constraint): g = x − 1 ≥ 0 must hold while ẋ = −1. Started inside
// the constraint it fires at the crossing t = 1; started already violated (x0 = 0.5) it fires at
// t0 = 0, where a plain guard would never see a crossing and the run would reach t_end. After a
// reset that lands in violation it fires at the reset time.
TEST_P(EventSemantics, ConstraintGuardFiresWhenViolatedAtStart) {
  Guard g;
  g.name = "constraint";
  g.function = [](double, VecRef x) { return x[0] - 1.0; };
  g.direction = Crossing::kFalling;
  g.terminal = true;
  g.constraint = true;
  auto flow = [](double, VecRef, VecOut dx) { dx[0] = -1.0; };
  hybrid::Simulator sim(one_mode(1, flow, {g}), options_for(GetParam()));
  const auto inside = sim.run(0, 0.0, hybrid::Vector::Constant(1, 2.0), 5.0);
  ASSERT_EQ(inside.trajectory.events.size(), 1u);
  EXPECT_NEAR(inside.trajectory.events[0].time, 1.0, 1e-8);
  const auto violated = sim.run(0, 0.0, hybrid::Vector::Constant(1, 0.5), 5.0);
  EXPECT_EQ(violated.status.reason, hybrid::StopReason::kTerminalEvent);
  ASSERT_EQ(violated.trajectory.events.size(), 1u);
  EXPECT_EQ(violated.trajectory.events[0].time, 0.0);
  g.constraint = false;
  hybrid::Simulator plain(one_mode(1, flow, {g}), options_for(GetParam()));
  EXPECT_EQ(plain.run(0, 0.0, hybrid::Vector::Constant(1, 0.5), 5.0).status.reason,
            hybrid::StopReason::kEndTime);

  // A reset into violation: at x = 3 (falling) the state jumps to 0.5, below the constraint.
  g.constraint = true;
  Guard jump;
  jump.name = "jump";
  jump.function = [](double, VecRef x) { return x[0] - 3.0; };
  jump.direction = Crossing::kFalling;
  jump.reset = [](double, VecRef) { return hybrid::Vector::Constant(1, 0.5); };
  hybrid::Simulator with_reset(one_mode(1, flow, {g, jump}), options_for(GetParam()));
  const auto r = with_reset.run(0, 0.0, hybrid::Vector::Constant(1, 4.0), 5.0);
  ASSERT_EQ(r.trajectory.events.size(), 2u);
  EXPECT_EQ(r.trajectory.events[1].guard_name, "constraint");
  EXPECT_NEAR(r.trajectory.events[1].time, 1.0, 1e-8);
  EXPECT_EQ(r.trajectory.events[1].time, r.trajectory.events[0].time);
}

INSTANTIATE_TEST_SUITE_P(Backends, EventSemantics, ::testing::ValuesIn(all_backends()), BackendName());

}  // namespace
}  // namespace stride::testing
