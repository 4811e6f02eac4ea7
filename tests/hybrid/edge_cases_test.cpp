// Event semantics 7 (issue #2): events at the end time, guards zero at t0, NaN from flows,
// guards and resets, guards that never fire, resets of the wrong dimension, event limits and
// terminal guards — each a documented status or a std::invalid_argument, never a hang.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "test_support.hpp"

namespace stride::testing {
namespace {

using hybrid::Crossing;
using hybrid::Guard;
using hybrid::StopReason;
using hybrid::VecOut;
using hybrid::VecRef;

class EdgeCases : public ::testing::TestWithParam<BackendCase> {};

const hybrid::RhsFunction kDown = [](double, VecRef, VecOut dx) { dx[0] = -1.0; };

Guard level_guard(double level, Crossing direction = Crossing::kFalling) {
  Guard g;
  g.name = "level";
  g.function = [level](double, VecRef x) { return x[0] - level; };
  g.direction = direction;
  return g;
}

// x = 1 − t crosses 1e-15 at t = 1 − 1e-15, just before t_end = 1: the event is located and
// logged, the run ends at t_end with status end_time.
TEST_P(EdgeCases, EventWithin1e15OfEndTime) {
  hybrid::Simulator sim(one_mode(1, kDown, {level_guard(1e-15)}), options_for(GetParam()));
  const auto r = sim.run(0, 0.0, hybrid::Vector::Ones(1), 1.0);
  EXPECT_EQ(r.status.reason, StopReason::kEndTime) << r.status.message;
  EXPECT_EQ(r.final_time, 1.0);
  ASSERT_LE(r.trajectory.events.size(), 1u);
  if (!r.trajectory.events.empty()) {
    EXPECT_NEAR(r.trajectory.events[0].time, 1.0, 1e-12);
  }
  EXPECT_NEAR(r.final_state[0], 0.0, 1e-12);
}

// A guard exactly zero at t0 does not fire at t0, whichever way the state then moves.
TEST_P(EdgeCases, GuardZeroAtStartDoesNotFireAtStart) {
  for (double direction : {-1.0, 1.0}) {
    auto sys = one_mode(1, [direction](double, VecRef, VecOut dx) { dx[0] = direction; },
                        {level_guard(0.0, Crossing::kEither)});
    hybrid::Simulator sim(sys, options_for(GetParam()));
    const auto r = sim.run(0, 0.0, hybrid::Vector::Zero(1), 1.0);
    EXPECT_EQ(r.status.reason, StopReason::kEndTime);
    EXPECT_TRUE(r.trajectory.events.empty()) << "moving " << direction;
  }
}

TEST_P(EdgeCases, FlowReturningNaNGivesNonFiniteStatus) {
  auto sys = one_mode(
      1,
      [](double t, VecRef, VecOut dx) { dx[0] = t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : 1.0; },
      {});
  hybrid::Simulator sim(sys, options_for(GetParam()));
  const auto r = sim.run(0, 0.0, hybrid::Vector::Zero(1), 1.0);
  EXPECT_EQ(r.status.reason, StopReason::kNonFinite) << r.status.message;
  EXPECT_NE(r.status.message.find("flow of mode 'm'"), std::string::npos) << r.status.message;
  EXPECT_LE(r.status.time, 0.5 + 1e-6);
}

TEST_P(EdgeCases, GuardReturningNaNGivesNonFiniteStatus) {
  Guard g;
  g.name = "bad";
  g.function = [](double t, VecRef) { return t > 0.25 ? std::numeric_limits<double>::quiet_NaN() : 1.0; };
  hybrid::Simulator sim(one_mode(1, kDown, {g}), options_for(GetParam()));
  const auto r = sim.run(0, 0.0, hybrid::Vector::Ones(1), 1.0);
  EXPECT_EQ(r.status.reason, StopReason::kNonFinite);
  EXPECT_NE(r.status.message.find("guard 'bad'"), std::string::npos) << r.status.message;
}

TEST_P(EdgeCases, ResetReturningNaNGivesNonFiniteStatus) {
  Guard g = level_guard(0.5);
  g.reset = [](double, VecRef) { return hybrid::Vector::Constant(1, std::nan("")); };
  hybrid::Simulator sim(one_mode(1, kDown, {g}), options_for(GetParam()));
  const auto r = sim.run(0, 0.0, hybrid::Vector::Ones(1), 1.0);
  EXPECT_EQ(r.status.reason, StopReason::kNonFinite);
  EXPECT_EQ(r.trajectory.events.size(), 1u);
}

TEST_P(EdgeCases, GuardThatNeverFiresReachesEndTime) {
  hybrid::Simulator sim(one_mode(1, kDown, {level_guard(-10.0)}), options_for(GetParam()));
  const auto r = sim.run(0, 0.0, hybrid::Vector::Ones(1), 2.0);
  EXPECT_EQ(r.status.reason, StopReason::kEndTime);
  EXPECT_TRUE(r.trajectory.events.empty());
  EXPECT_NEAR(r.final_state[0], -1.0, 1e-9);
}

TEST_P(EdgeCases, ResetOfWrongDimensionThrowsWithMessage) {
  Guard g = level_guard(0.5);
  g.reset = [](double, VecRef) { return hybrid::Vector::Zero(3); };
  hybrid::Simulator sim(one_mode(1, kDown, {g}), options_for(GetParam()));
  try {
    (void)sim.run(0, 0.0, hybrid::Vector::Ones(1), 1.0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected dimension 1, got 3"), std::string::npos) << e.what();
  }
}

TEST_P(EdgeCases, WrongInitialDimensionAndNaNStateThrow) {
  hybrid::Simulator sim(one_mode(1, kDown, {}), options_for(GetParam()));
  EXPECT_THROW((void)sim.run(0, 0.0, hybrid::Vector::Ones(2), 1.0), std::invalid_argument);
  EXPECT_THROW((void)sim.run(0, 0.0, hybrid::Vector::Constant(1, std::nan("")), 1.0), std::invalid_argument);
  EXPECT_THROW((void)sim.run(0, 1.0, hybrid::Vector::Ones(1), 0.0), std::invalid_argument);
  EXPECT_THROW((void)sim.run("nope", 0.0, hybrid::Vector::Ones(1), 1.0), std::invalid_argument);
  EXPECT_THROW((void)sim.run(3, 0.0, hybrid::Vector::Ones(1), 1.0), std::invalid_argument);
}

// A user exception inside the integrator's callbacks propagates unchanged (not through C).
TEST_P(EdgeCases, ExceptionFromFlowPropagates) {
  auto sys = one_mode(1,
                      [](double t, VecRef, VecOut dx) {
                        if (t > 0.3) throw std::runtime_error("model bug");
                        dx[0] = 1.0;
                      },
                      {});
  hybrid::Simulator sim(sys, options_for(GetParam()));
  EXPECT_THROW((void)sim.run(0, 0.0, hybrid::Vector::Zero(1), 1.0), std::runtime_error);
  // The simulator remains usable afterwards.
  EXPECT_THROW((void)sim.run(0, 0.0, hybrid::Vector::Zero(1), 1.0), std::runtime_error);
}

TEST_P(EdgeCases, EventLimitStopsTheRun) {
  Guard g = level_guard(0.0);
  g.reset = [](double, VecRef) { return hybrid::Vector::Ones(1); };  // teleport up again
  auto opts = options_for(GetParam());
  opts.max_events = 5;
  hybrid::Simulator sim(one_mode(1, kDown, {g}), opts);
  const auto r = sim.run(0, 0.0, hybrid::Vector::Ones(1), 100.0);
  EXPECT_EQ(r.status.reason, StopReason::kEventLimit);
  ASSERT_EQ(r.trajectory.events.size(), 5u);
  EXPECT_NEAR(r.trajectory.events[4].time, 5.0, 1e-9);
}

TEST_P(EdgeCases, TerminalGuardEndsTheRun) {
  Guard g = level_guard(0.25);
  g.terminal = true;
  hybrid::Simulator sim(one_mode(1, kDown, {g}), options_for(GetParam()));
  const auto r = sim.run(0, 0.0, hybrid::Vector::Ones(1), 10.0);
  EXPECT_EQ(r.status.reason, StopReason::kTerminalEvent);
  EXPECT_NEAR(r.status.time, 0.75, 1e-10);
  EXPECT_TRUE(r.trajectory.events.at(0).terminal);
}

// A reset that lands the state on the far side of the guard by more than the re-arm
// tolerance, moving further away, is a genuine crossing: the run does not sink silently.
TEST_P(EdgeCases, StuckStateIsNotLostThroughTheFloor) {
  constexpr double g = 9.81;
  Guard floor;
  floor.name = "floor";
  floor.function = [](double, VecRef x) { return x[0]; };
  floor.direction = Crossing::kFalling;
  floor.reset = [](double, VecRef x) { return (hybrid::Vector(2) << x[0], 0.0).finished(); };  // e = 0
  auto sys = one_mode(2, [](double, VecRef x, VecOut dx) { dx << x[1], -g; }, {floor});
  auto opts = options_for(GetParam());
  opts.max_events = 200;
  hybrid::Simulator sim(sys, opts);
  const auto r = sim.run(0, 0.0, (hybrid::Vector(2) << 0.1, 0.0).finished(), 2.0);
  EXPECT_FALSE(r.status.ok());  // event limit (or Zeno): a sticking contact needs its own mode
  // Each re-armed crossing lets the ball sink at most rearm_tolerance (1e-9 m) more.
  for (const auto& seg : r.trajectory.segments) EXPECT_GE(seg.x_end[0], -1e-9 * (opts.max_events + 1));
}

// Modes of different dimension: a reset that grows the state from 1 to 2.
TEST_P(EdgeCases, ResetMayChangeDimension) {
  hybrid::Mode a;
  a.name = "a";
  a.dimension = 1;
  a.flow.rhs = kDown;
  Guard g = level_guard(0.0);
  g.target_mode = "b";
  g.reset = [](double, VecRef x) { return (hybrid::Vector(2) << x[0], 2.0).finished(); };
  a.guards = {g};
  hybrid::Mode b;
  b.name = "b";
  b.dimension = 2;
  b.flow.rhs = [](double, VecRef x, VecOut dx) { dx << x[1], 0.0; };
  hybrid::Simulator sim(hybrid::HybridSystem({a, b}), options_for(GetParam()));
  const auto r = sim.run("a", 0.0, hybrid::Vector::Ones(1), 2.0);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_EQ(r.trajectory.events.size(), 1u);
  EXPECT_EQ(r.final_mode, 1);
  ASSERT_EQ(r.final_state.size(), 2);
  EXPECT_NEAR(r.final_state[0], 2.0, 1e-8);  // 0 + 2 · (2 − 1)
  EXPECT_EQ(r.trajectory.sample(1.5).size(), 2);
  EXPECT_EQ(r.trajectory.sample(0.5).size(), 1);
}

INSTANTIATE_TEST_SUITE_P(Backends, EdgeCases, ::testing::ValuesIn(all_backends()), BackendName());

}  // namespace
}  // namespace stride::testing
