// Event semantics 1 and 2 (issue #2): the bouncing ball against its analytic impact times,
// many bounces, and Zeno accumulation — on every back end.
#include "stride/models/classic/bouncing_ball.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace stride::testing {
namespace {

using models::BouncingBallParams;

class BouncingBall : public ::testing::TestWithParam<BackendCase> {};

double energy(const BouncingBallParams& p, const hybrid::Vector& x) {
  return 0.5 * x[1] * x[1] + p.gravity * x[0];
}

// Analytic reference: t_k = t1 + (2 v1 / g) Σ_{j<k} e^j with t1 = sqrt(2 h / g).
// atol 1e-15: by bounce 40 the flight height is 0.8^80 m ≈ 2e-8 m, so an absolute tolerance
// of 1e-12 m alone would allow 1e-4 relative errors in the last flights.
TEST_P(BouncingBall, ImpactTimesMatchAnalyticAtTightTolerance) {
  BouncingBallParams p;  // h = 1 m at rest, g = 9.81, e = 0.8
  hybrid::Simulator sim(models::make_bouncing_ball(p), options_for(GetParam(), 1e-12, 1e-15));
  const double t_end =
      0.5 * (models::bouncing_ball_impact_time(p, 40) + models::bouncing_ball_impact_time(p, 41));
  const auto r = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), t_end);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_EQ(r.trajectory.events.size(), 40u);
  for (int k = 1; k <= 40; ++k) {
    const double exact = models::bouncing_ball_impact_time(p, k);
    EXPECT_NEAR(r.trajectory.events[static_cast<size_t>(k - 1)].time, exact, 1e-10 * exact) << "impact " << k;
  }
}

// e = 0.8 accumulates at t∞ = 9 t1 ≈ 4.064 s: every bounce up to the Zeno stop is found, in
// order, with energy decreasing and the ball never more than 1e-9 m below the floor. The stop
// comes when bounces no longer rise above rearm_tolerance (1e-9 m): about bounce 49.
TEST_P(BouncingBall, AllBouncesUntilZenoStopAreDetectedAndPhysical) {
  BouncingBallParams p;
  hybrid::Simulator sim(models::make_bouncing_ball(p), options_for(GetParam(), 1e-12, 1e-15));
  const double t_inf = models::bouncing_ball_zeno_time(p);
  const auto r = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 10.0);
  EXPECT_EQ(r.status.reason, hybrid::StopReason::kZeno) << r.status.message;
  EXPECT_LT(r.status.time, t_inf);
  const auto& ev = r.trajectory.events;
  ASSERT_GT(ev.size(), 45u);
  double previous_energy = energy(p, models::bouncing_ball_initial_state(p));
  for (size_t k = 0; k < ev.size(); ++k) {
    const double exact = models::bouncing_ball_impact_time(p, static_cast<int>(k + 1));
    EXPECT_NEAR(ev[k].time, exact, 1e-9 * exact) << "impact " << k + 1;
    EXPECT_GE(ev[k].state_before[0], -1e-9);
    const double e_after = energy(p, ev[k].state_after);
    EXPECT_LT(e_after, previous_energy) << "impact " << k + 1;
    previous_energy = e_after;
  }
  // The dense output never dips below the floor either.
  for (const auto& seg : r.trajectory.segments) {
    for (int i = 0; i <= 20; ++i) {
      const double t = seg.t_begin + (seg.t_end - seg.t_begin) * i / 20.0;
      EXPECT_GE(seg.sample(t)[0], -1e-9);
    }
  }
}

// 1000 bounces: with e = 0.8 the flights drop below the 1 nm resolution (rearm_tolerance)
// after ≈ 49 bounces, and below double precision (flight 0.9·0.8^k s < 1e-15 s) after ≈ 150,
// so 1000 bounces cannot exist at e = 0.8; the 1000-bounce run uses e = 0.995, whose
// 1000th flight is still 6 mm high.
TEST_P(BouncingBall, ThousandBouncesAllDetected) {
  BouncingBallParams p;
  p.restitution = 0.995;
  hybrid::Simulator sim(models::make_bouncing_ball(p), options_for(GetParam(), 1e-12, 1e-14));
  const double t_end =
      0.5 * (models::bouncing_ball_impact_time(p, 1000) + models::bouncing_ball_impact_time(p, 1001));
  const auto r = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), t_end);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  ASSERT_EQ(r.trajectory.events.size(), 1000u);
  double previous_energy = energy(p, models::bouncing_ball_initial_state(p));
  for (size_t k = 0; k < 1000; ++k) {
    const auto& e = r.trajectory.events[k];
    const double exact = models::bouncing_ball_impact_time(p, static_cast<int>(k + 1));
    EXPECT_NEAR(e.time, exact, 1e-9 * exact) << "impact " << k + 1;
    EXPECT_GE(e.state_before[0], -1e-9);
    EXPECT_LT(energy(p, e.state_after), previous_energy);
    previous_energy = energy(p, e.state_after);
  }
}

// Zeno (e = 0.5): stops with a Zeno status before t∞ = 3 sqrt(2/g), in bounded time.
TEST_P(BouncingBall, ZenoStopsBeforeAccumulationTime) {
  BouncingBallParams p;
  p.restitution = 0.5;
  hybrid::Simulator sim(models::make_bouncing_ball(p), options_for(GetParam(), 1e-10, 1e-12));
  const double t_inf = models::bouncing_ball_zeno_time(p);
  EXPECT_NEAR(t_inf, 3.0 * std::sqrt(2.0 / 9.81), 1e-15);
  const auto r = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 5.0);
  EXPECT_EQ(r.status.reason, hybrid::StopReason::kZeno) << r.status.message;
  EXPECT_LT(r.status.time, t_inf);
  EXPECT_GT(r.status.time, t_inf - 1e-3);
  EXPECT_NE(r.status.message.find("Zeno"), std::string::npos);
  EXPECT_LT(r.trajectory.events.size(), 100u);
}

// Dense output between impacts equals the parabola h(t) = 1 − g t²/2 before the first one.
TEST_P(BouncingBall, DenseOutputMatchesFreeFall) {
  BouncingBallParams p;
  hybrid::Simulator sim(models::make_bouncing_ball(p), options_for(GetParam(), 1e-12, 1e-12));
  const auto r = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 0.4);
  ASSERT_TRUE(r.status.ok());
  for (double t = 0.0; t <= 0.4; t += 0.0137) {
    EXPECT_NEAR(r.trajectory.sample(t)[0], 1.0 - 0.5 * p.gravity * t * t, 1e-10) << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, BouncingBall, ::testing::ValuesIn(all_backends()), BackendName());

}  // namespace
}  // namespace stride::testing
