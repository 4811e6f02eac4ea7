// Issue #9, hybrid core: the crossing direction each event observed, the guard that ended a run
// (typed, not in a message), and SimulationObserver (step and event callbacks, kStop) — on
// every back end.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "stride/models/classic/bouncing_ball.hpp"
#include "test_support.hpp"

namespace stride::testing {
namespace {

using hybrid::Crossing;
using hybrid::EventRecord;
using hybrid::Guard;
using hybrid::ObserverAction;
using hybrid::SimulationObserver;
using hybrid::StopReason;
using hybrid::VecOut;
using hybrid::VecRef;
using hybrid::Vector;
using models::BouncingBallParams;

class Observer : public ::testing::TestWithParam<BackendCase> {};

constexpr double kPi = std::numbers::pi;

// x(t) = sin t (ẋ = cos t) with a guard g = x of direction `direction` and no reset.
hybrid::HybridSystem sine_system(Crossing direction) {
  Guard g;
  g.name = "zero";
  g.function = [](double, VecRef x) { return x[0]; };
  g.direction = direction;
  return one_mode(1, [](double t, VecRef, VecOut dx) { dx[0] = std::cos(t); }, {g});
}

// --- Crossing direction ------------------------------------------------------------------------

// g = sin t crosses at kπ with ġ = cos kπ = (−1)^k: falling at π and 3π, rising at 2π. A kEither
// guard records the way it actually crossed; a one-way guard records its own direction.
TEST_P(Observer, DirectionRecordedForRisingAndFallingCrossings) {
  hybrid::Simulator sim(sine_system(Crossing::kEither), options_for(GetParam()));
  const auto r = sim.run(0, 0.0, Vector::Zero(1), 3.5 * kPi);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const auto& ev = r.trajectory.events;
  ASSERT_EQ(ev.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(ev[k].time, static_cast<double>(k + 1) * kPi, 1e-8);
    EXPECT_EQ(ev[k].direction, k % 2 == 0 ? Crossing::kFalling : Crossing::kRising) << "event " << k;
  }
  for (const Crossing one_way : {Crossing::kRising, Crossing::kFalling}) {
    hybrid::Simulator s(sine_system(one_way), options_for(GetParam()));
    const auto ro = s.run(0, 0.0, Vector::Zero(1), 3.5 * kPi);
    ASSERT_FALSE(ro.trajectory.events.empty());
    for (const EventRecord& e : ro.trajectory.events) EXPECT_EQ(e.direction, one_way);
  }
}

// Two guards cross at π: g0 = x (kFalling) and g1 = −x (kEither, higher priority, so taken),
// which rises there (−sin t goes from negative to positive). The taken guard's direction is
// recorded, whether the back end or the simultaneity window found it.
TEST_P(Observer, DirectionOfTheTakenGuardAmongSimultaneousCrossings) {
  Guard g0;
  g0.name = "down";
  g0.function = [](double, VecRef x) { return x[0]; };
  g0.direction = Crossing::kFalling;
  Guard g1;
  g1.name = "mirror";
  g1.function = [](double, VecRef x) { return -x[0]; };
  g1.direction = Crossing::kEither;
  g1.priority = 1;
  hybrid::Simulator sim(one_mode(1, [](double t, VecRef, VecOut dx) { dx[0] = std::cos(t); }, {g0, g1}),
                        options_for(GetParam()));
  const auto r = sim.run(0, 0.0, Vector::Zero(1), 1.5 * kPi);
  ASSERT_EQ(r.trajectory.events.size(), 1u);
  const EventRecord& e = r.trajectory.events[0];
  EXPECT_NEAR(e.time, kPi, 1e-8);
  EXPECT_EQ(e.guard, 1);
  EXPECT_EQ(e.crossing_guards, (std::vector<int>{1, 0}));
  EXPECT_EQ(e.direction, Crossing::kRising);
}

// A constraint guard violated at t0 fires there with its own direction.
TEST_P(Observer, ConstraintFiredAtStartRecordsTheGuardDirection) {
  for (const Crossing direction : {Crossing::kFalling, Crossing::kRising}) {
    Guard c;
    c.name = "must_hold";
    // kFalling states g >= 0, kRising states g <= 0: both violated by 0.5 at x = 0.
    c.function = [direction](double, VecRef x) {
      return direction == Crossing::kFalling ? x[0] - 0.5 : 0.5 - x[0];
    };
    c.direction = direction;
    c.constraint = true;
    c.terminal = true;
    hybrid::Simulator sim(one_mode(1, [](double, VecRef, VecOut dx) { dx[0] = 1.0; }, {c}),
                          options_for(GetParam()));
    const auto r = sim.run(0, 0.0, Vector::Zero(1), 1.0);
    EXPECT_EQ(r.status.reason, StopReason::kTerminalEvent);
    ASSERT_EQ(r.trajectory.events.size(), 1u);
    EXPECT_EQ(r.trajectory.events[0].time, 0.0);
    EXPECT_EQ(r.trajectory.events[0].direction, direction);
  }
}

// --- The guard that ended a run ----------------------------------------------------------------

// Mode "up" (ẋ = 1) switches at x = 1 (t = 1) to mode "down" (ẋ = −1), whose guards are
// "never" (x + 100) and the terminal "floor" (x falling through 0, at t = 2): the status names
// guard 1 of mode 1, not the defaults 0 / 0.
TEST_P(Observer, TerminalEventReportsItsGuard) {
  hybrid::Mode up;
  up.name = "up";
  up.dimension = 1;
  up.flow.rhs = [](double, VecRef, VecOut dx) { dx[0] = 1.0; };
  Guard sw;
  sw.name = "switch";
  sw.function = [](double, VecRef x) { return x[0] - 1.0; };
  sw.direction = Crossing::kRising;
  sw.target_mode = "down";
  up.guards = {sw};
  hybrid::Mode down;
  down.name = "down";
  down.dimension = 1;
  down.flow.rhs = [](double, VecRef, VecOut dx) { dx[0] = -1.0; };
  Guard never;
  never.name = "never";
  never.function = [](double, VecRef x) { return x[0] + 100.0; };
  never.direction = Crossing::kFalling;
  Guard floor;
  floor.name = "floor";
  floor.function = [](double, VecRef x) { return x[0]; };
  floor.direction = Crossing::kFalling;
  floor.terminal = true;
  down.guards = {never, floor};
  hybrid::Simulator sim(hybrid::HybridSystem({up, down}), options_for(GetParam()));
  const auto r = sim.run("up", 0.0, Vector::Zero(1), 10.0);
  EXPECT_EQ(r.status.reason, StopReason::kTerminalEvent);
  EXPECT_NEAR(r.status.time, 2.0, 1e-9);
  ASSERT_TRUE(r.status.guard.has_value());
  EXPECT_EQ(*r.status.guard, 1);
  EXPECT_EQ(r.status.guard_name, "floor");
  EXPECT_EQ(r.status.guard_mode, 1);
  EXPECT_EQ(r.status.message, "terminal guard 'floor' fired");  // unchanged
}

// The ball (e = 0.8) ends with kZeno naming its impact guard; with max_events = 3 it ends with
// kEventLimit at the third impact time (analytic), naming it too; at end_time no guard is named.
TEST_P(Observer, ZenoAndEventLimitNameTheLastGuard) {
  const BouncingBallParams p;
  const hybrid::HybridSystem ball = models::make_bouncing_ball(p);
  hybrid::Simulator zeno_sim(ball, options_for(GetParam(), 1e-12, 1e-15));
  const auto z = zeno_sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 10.0);
  ASSERT_EQ(z.status.reason, StopReason::kZeno) << z.status.message;
  ASSERT_TRUE(z.status.guard.has_value());
  EXPECT_EQ(*z.status.guard, 0);
  EXPECT_EQ(z.status.guard_name, "impact");
  EXPECT_EQ(z.status.guard_mode, 0);

  auto o = options_for(GetParam());
  o.max_events = 3;
  hybrid::Simulator limit_sim(ball, o);
  const auto l = limit_sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 10.0);
  ASSERT_EQ(l.status.reason, StopReason::kEventLimit);
  EXPECT_NEAR(l.status.time, models::bouncing_ball_impact_time(p, 3), 1e-8);
  EXPECT_EQ(l.status.guard, 0);
  EXPECT_EQ(l.status.guard_name, "impact");

  const auto e = limit_sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 0.1);
  EXPECT_EQ(e.status.reason, StopReason::kEndTime);
  EXPECT_FALSE(e.status.guard.has_value());
  EXPECT_TRUE(e.status.guard_name.empty());
  EXPECT_EQ(e.status.guard_mode, -1);
}

// --- SimulationObserver ------------------------------------------------------------------------

// on_event returning kStop at the first impact: the run ends there (t1 = sqrt(2h/g)) with the
// post-impact state (0, e·sqrt(2gh)), one event recorded, the status naming the guard.
TEST_P(Observer, StopAtTheFirstEvent) {
  const BouncingBallParams p;
  hybrid::Simulator sim(models::make_bouncing_ball(p), options_for(GetParam()));
  int calls = 0;
  SimulationObserver observer;
  observer.on_event = [&](const EventRecord& e) {
    ++calls;
    EXPECT_EQ(e.guard_name, "impact");
    return ObserverAction::kStop;
  };
  const auto r = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 10.0, observer);
  const double t1 = std::sqrt(2.0 * p.height / p.gravity);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r.status.reason, StopReason::kObserverStop);
  EXPECT_EQ(hybrid::to_string(r.status.reason), "observer_stop");
  EXPECT_TRUE(r.status.ok());
  EXPECT_NEAR(r.status.time, t1, 1e-9);
  EXPECT_EQ(r.final_time, r.status.time);
  ASSERT_EQ(r.trajectory.events.size(), 1u);
  EXPECT_EQ(r.status.guard, 0);
  EXPECT_EQ(r.status.guard_name, "impact");
  EXPECT_NEAR(r.final_state[0], 0.0, 1e-9);
  EXPECT_NEAR(r.final_state[1], p.restitution * std::sqrt(2.0 * p.gravity * p.height), 1e-7);
  // The simulator is reusable: without the observer the same run goes on to t_end = 1 s.
  const auto full = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 1.0);
  EXPECT_EQ(full.status.reason, StopReason::kEndTime);
}

// on_step returning kStop at the fifth step: the run ends at that step's end, with the state the
// observer saw, which is free fall x = h − g t²/2 (before the first impact).
TEST_P(Observer, StopFromOnStep) {
  const BouncingBallParams p;
  hybrid::Simulator sim(models::make_bouncing_ball(p), options_for(GetParam()));
  int steps = 0;
  double t_seen = 0.0;
  Vector x_seen;
  SimulationObserver observer;
  observer.on_step = [&](double t, VecRef x, int mode) {
    EXPECT_EQ(mode, 0);
    t_seen = t;
    x_seen = x;
    return ++steps == 5 ? ObserverAction::kStop : ObserverAction::kContinue;
  };
  const auto r = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 10.0, observer);
  EXPECT_EQ(steps, 5);
  EXPECT_EQ(r.status.reason, StopReason::kObserverStop);
  EXPECT_FALSE(r.status.guard.has_value());
  EXPECT_EQ(r.status.time, t_seen);
  EXPECT_EQ(r.final_state, x_seen);
  EXPECT_EQ(r.counters.steps, 5);
  ASSERT_LT(t_seen, std::sqrt(2.0 * p.height / p.gravity));
  EXPECT_NEAR(x_seen[0], p.height - 0.5 * p.gravity * t_seen * t_seen, 1e-8);
  EXPECT_NEAR(x_seen[1], -p.gravity * t_seen, 1e-8);
  EXPECT_TRUE(r.trajectory.events.empty());
}

// An observer that only watches counts exactly SolverCounters::steps steps, sees increasing
// times on the analytic solution, sees every step cut by an event end at that event's x⁻
// (just before on_event), and leaves the run bit-identical to one without observer — with and
// without dense output, through restarting events (ball), pass-through events (sine), a
// terminal event and the end time.
struct Watch {
  long steps = 0;
  std::vector<double> times;
  std::vector<Vector> states;
  std::vector<long> step_before_event;  ///< index into times of the last on_step before each event
  SimulationObserver observer() {
    SimulationObserver o;
    o.on_step = [this](double t, VecRef x, int) {
      ++steps;
      times.push_back(t);
      states.emplace_back(x);
      return ObserverAction::kContinue;
    };
    o.on_event = [this](const EventRecord&) {
      step_before_event.push_back(static_cast<long>(times.size()) - 1);
      return ObserverAction::kContinue;
    };
    return o;
  }
};

void expect_same_run(const hybrid::SimulationResult& a, const hybrid::SimulationResult& b) {
  EXPECT_EQ(a.status.reason, b.status.reason);
  EXPECT_EQ(a.status.time, b.status.time);
  EXPECT_EQ(a.final_state, b.final_state);
  EXPECT_EQ(a.counters.steps, b.counters.steps);
  EXPECT_EQ(a.counters.rhs_evaluations, b.counters.rhs_evaluations);
  ASSERT_EQ(a.trajectory.events.size(), b.trajectory.events.size());
  for (size_t k = 0; k < a.trajectory.events.size(); ++k) {
    EXPECT_EQ(a.trajectory.events[k].time, b.trajectory.events[k].time);
    EXPECT_EQ(a.trajectory.events[k].state_after, b.trajectory.events[k].state_after);
  }
}

TEST_P(Observer, CountedStepsEqualSolverCountersBallAndSine) {
  const BouncingBallParams p;
  for (const bool dense : {true, false}) {
    auto o = options_for(GetParam());
    o.record_dense_output = dense;
    // Ball: 6 bounces (restarting events) to the end time.
    hybrid::Simulator ball(models::make_bouncing_ball(p), o);
    const Vector x0 = models::bouncing_ball_initial_state(p);
    const double t_end =
        0.5 * (models::bouncing_ball_impact_time(p, 6) + models::bouncing_ball_impact_time(p, 7));
    Watch w;
    const auto r = ball.run("flight", 0.0, x0, t_end, w.observer());
    ASSERT_EQ(r.status.reason, StopReason::kEndTime);
    ASSERT_EQ(r.trajectory.events.size(), 6u);
    EXPECT_EQ(w.steps, r.counters.steps) << "dense " << dense;
    for (size_t k = 1; k < w.times.size(); ++k) {
      EXPECT_LT(w.times[k - 1], w.times[k]);
    }
    EXPECT_EQ(w.times.back(), t_end);
    ASSERT_EQ(w.step_before_event.size(), 6u);
    for (size_t k = 0; k < 6; ++k) {
      const auto i = static_cast<size_t>(w.step_before_event[k]);
      EXPECT_EQ(w.times[i], r.trajectory.events[k].time) << "impact " << k + 1;
      EXPECT_EQ(w.states[i], r.trajectory.events[k].state_before) << "impact " << k + 1;
    }
    expect_same_run(r, ball.run("flight", 0.0, x0, t_end));

    // Sine: three pass-through events (no restart) to the end time; x = sin t at every step.
    hybrid::Simulator sine(sine_system(Crossing::kEither), o);
    Watch ws;
    const auto rs = sine.run(0, 0.0, Vector::Zero(1), 3.5 * kPi, ws.observer());
    ASSERT_EQ(rs.status.reason, StopReason::kEndTime);
    ASSERT_EQ(rs.trajectory.events.size(), 3u);
    EXPECT_EQ(ws.steps, rs.counters.steps) << "dense " << dense;
    for (size_t k = 0; k < ws.times.size(); ++k) {
      EXPECT_NEAR(ws.states[k][0], std::sin(ws.times[k]), 1e-7) << "t = " << ws.times[k];
      if (k > 0) {
        EXPECT_LT(ws.times[k - 1], ws.times[k]);
      }
    }
    expect_same_run(rs, sine.run(0, 0.0, Vector::Zero(1), 3.5 * kPi));
  }
}

TEST_P(Observer, CountedStepsEqualSolverCountersTerminalEvent) {
  Guard g;
  g.name = "level";
  g.function = [](double, VecRef x) { return x[0] - 0.25; };
  g.direction = Crossing::kFalling;
  g.terminal = true;
  // x = cos t reaches 0.25 at t = acos(0.25).
  hybrid::Simulator sim(one_mode(2, [](double, VecRef x, VecOut dx) { dx << x[1], -x[0]; }, {g}),
                        options_for(GetParam()));
  Watch w;
  const auto r = sim.run(0, 0.0, Vector{{1.0, 0.0}}, 10.0, w.observer());
  ASSERT_EQ(r.status.reason, StopReason::kTerminalEvent);
  EXPECT_NEAR(r.status.time, std::acos(0.25), 1e-9);
  EXPECT_EQ(w.steps, r.counters.steps);
  EXPECT_EQ(w.times.back(), r.status.time);  // the last step is cut by the terminal event
  expect_same_run(r, sim.run(0, 0.0, Vector{{1.0, 0.0}}, 10.0));
}

INSTANTIATE_TEST_SUITE_P(Backends, Observer, ::testing::ValuesIn(all_backends()), BackendName());

}  // namespace
}  // namespace stride::testing
