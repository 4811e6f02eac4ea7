// Two-dimensional basin slice of an HZD gait (classify_hzd_slice, studies/hzd_verification.hpp)
// on the shipped Bauer test gait: the transverse direction is a pure swing-knee rate error on
// the section (checked against the walker's outputs and guard), the slice's row at zero offset
// is the 1-D basin scan of verify_hzd_gait (an independent run), the fixed point converges, the
// grid does not depend on the thread count, and bad options are rejected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "stride/models/hzd/walker_model.hpp"
#include "stride/models/registry.hpp"
#include "stride/studies/hzd_verification.hpp"

namespace {

using namespace stride;
using studies::HzdBasinOutcome;

const models::hzd::FiveLinkWalker& walker() {
  static const models::hzd::WalkerModel bauer =
      models::hzd::make_walker_model("bauer", models::find_model("hzd.bauer").defaults);
  return *bauer.walker;
}

// The HZD scenarios' basin settings (scenarios/hzd_*.toml): rtol 1e-8.
hybrid::SimulatorOptions basin_solver() {
  hybrid::SimulatorOptions so;
  so.rtol = 1e-8;
  so.atol = 1e-9;
  return so;
}

// The verification's closed-form L1* (adaptive), computed once.
double l1_star() {
  static const double l1 = [] {
    studies::HzdVerificationOptions vo;
    vo.solver = basin_solver();
    vo.basin = false;
    vo.contact_check = false;
    return *studies::verify_hzd_gait(walker(), vo).adaptive.closed_form.l1_star;
  }();
  return l1;
}

// L1⁻ on [0.5, 1.5]·L1* in steps of 0.125 (the 1-D scan's points below) × swing-hip offsets
// −3 … 3 rad/s (0 on the middle row), the 1-D basin's rules (60 returns, 1e-4, no contraction).
studies::HzdSliceOptions slice_options(int threads) {
  studies::HzdSliceOptions o;
  o.simulator = basin_solver();
  o.l1_factor_lo = 0.5;
  o.l1_factor_hi = 1.5;
  o.l1_points = 9;
  o.joint = 1;
  o.offset_lo = -3.0;
  o.offset_hi = 3.0;
  o.offset_points = 5;
  o.threads = threads;
  return o;
}

const studies::HzdBasinSlice& slice() {
  static const studies::HzdBasinSlice s = studies::classify_hzd_slice(walker(), l1_star(), slice_options(2));
  return s;
}

// The transverse direction is a tracking-rate error of the swing joint alone: y = 0 and
// ẏ = −offset · e_joint from the walker's own output map (eqs. (44)-(45)), θ and the touchdown
// guard unchanged (the state stays on the section), and L1 shifted by offset · ∂L1/∂q̇ as the
// slice reports it (L1 linear in q̇).
TEST(HzdBasinSlice, OffsetIsASwingJointRateErrorOnTheSection) {
  const auto& w = walker();
  const double theta = w.gait().theta_minus, offset = 0.7;
  const Eigen::VectorXd x0 = w.surface_state(theta, l1_star());
  const auto& impact = w.system()->mode(0).guards.front();
  for (int joint : {1, 3}) {
    SCOPED_TRACE(joint);
    const Eigen::VectorXd x = x0 + offset * studies::hzd_joint_velocity_direction(joint);
    Eigen::VectorXd y(4), ydot(4), y0(4), ydot0(4);
    w.outputs(x, y, ydot);
    w.outputs(x0, y0, ydot0);
    EXPECT_LT(y.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(ydot0.cwiseAbs().maxCoeff(), 1e-9);
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(4);
    expected(joint) = -offset;  // y = h_r(θ) − q_J (virtual_output.hpp, the sign of eq. (44))
    EXPECT_LT((ydot - ydot0 - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_DOUBLE_EQ(w.theta(x), w.theta(x0));
    EXPECT_EQ(impact.function(0.0, x), impact.function(0.0, x0));  // positions untouched
    EXPECT_NEAR(std::abs(impact.function(0.0, x0)), 0.0, 1e-12);   // on the section
  }
  studies::HzdSliceOptions o = slice_options(1);
  o.l1_points = 2;
  o.offset_points = 2;
  o.max_steps = 1;
  const auto s = studies::classify_hzd_slice(w, l1_star(), o);
  const Eigen::VectorXd x = x0 + offset * studies::hzd_joint_velocity_direction(1);
  EXPECT_NEAR(w.angular_momentum(x), l1_star() + offset * s.l1_per_offset, 1e-12 * std::abs(l1_star()));
  EXPECT_NE(s.l1_per_offset, 0.0);
  EXPECT_EQ(s.joint_name, "swing hip");
}

// (i) The row at zero offset is the 1-D basin's classification of the same L1⁻: the scan of
// verify_hzd_gait on [1.5, 0.5]·L1* with 4 points per side (the same 9 values; no bisection,
// the brackets are already within edge_tolerance) — an independent run with its own maps.
TEST(HzdBasinSlice, ZeroOffsetRowIsTheOneDimensionalBasin) {
  studies::HzdVerificationOptions vo;
  vo.solver = basin_solver();
  vo.contact_check = false;
  vo.basin_lower = 1.5;
  vo.basin_upper = 0.5;
  vo.basin_scan_points = 4;
  vo.edge_tolerance = 0.2;
  vo.threads = 2;
  const auto v = studies::verify_hzd_gait(walker(), vo);
  ASSERT_EQ(v.basin_samples.size(), 9u) << v.basin_note;
  const auto& s = slice();
  ASSERT_EQ(s.offsets.size(), 5u);
  ASSERT_EQ(s.offsets[2], 0.0);
  ASSERT_EQ(s.l1_factors.size(), 9u);
  int converged = 0;
  for (std::size_t c = 0; c < 9; ++c) {
    const auto& grid = s.at(2, c);
    // The 1-D samples ascend in L1⁻, i.e. descend in the factor (L1* < 0).
    const auto& line = v.basin_samples[8 - c];
    SCOPED_TRACE(s.l1_factors[c]);
    EXPECT_NEAR(grid.l1, line.l1, 1e-12 * std::abs(l1_star()));
    EXPECT_EQ(grid.offset, 0.0);
    EXPECT_EQ(grid.outcome, line.outcome);
    EXPECT_EQ(grid.label(), line.label());
    converged += grid.outcome == HzdBasinOutcome::kConverged;
  }
  // Both sides leave the basin inside the line (lo/hi brackets exist), so the row is no tautology.
  EXPECT_TRUE(v.lo_bracket && v.hi_bracket) << v.basin_note;
  EXPECT_GT(converged, 1);
  EXPECT_LT(converged, 9);
}

// (ii) The fixed point converges at its first return (the full model's fixed point is L1* to
// 1e-8, hzd_verification_test.cpp), and the grid's sample at (L1*, 0) is the same sample.
TEST(HzdBasinSlice, FixedPointConverges) {
  const auto& s = slice();
  EXPECT_EQ(s.fixed_point.outcome, HzdBasinOutcome::kConverged);
  EXPECT_EQ(s.fixed_point.steps, 1);
  EXPECT_EQ(s.fixed_point.l1, l1_star());
  ASSERT_EQ(s.l1_factors[4], 1.0);
  EXPECT_EQ(s.at(2, 4).label(), s.fixed_point.label());
  EXPECT_EQ(s.at(2, 4).steps, s.fixed_point.steps);
  // The counts and extents summarize the grid.
  EXPECT_EQ(s.samples.size(), 45u);
  EXPECT_EQ(s.converged + s.fell + s.failed + s.not_converged, 45);
  ASSERT_TRUE(s.l1_factor_extent && s.offset_extent);
  double lo = 10, hi = -10, olo = 10, ohi = -10;
  for (std::size_t r = 0; r < 5; ++r)
    for (std::size_t c = 0; c < 9; ++c)
      if (s.at(r, c).outcome == HzdBasinOutcome::kConverged) {
        lo = std::min(lo, s.l1_factors[c]);
        hi = std::max(hi, s.l1_factors[c]);
        olo = std::min(olo, s.offsets[r]);
        ohi = std::max(ohi, s.offsets[r]);
      }
  EXPECT_EQ((*s.l1_factor_extent)[0], lo);
  EXPECT_EQ((*s.l1_factor_extent)[1], hi);
  EXPECT_EQ((*s.offset_extent)[0], olo);
  EXPECT_EQ((*s.offset_extent)[1], ohi);
  EXPECT_DOUBLE_EQ(s.converged_fraction(), s.converged / 45.0);
}

// (iii) One worker or two: the same outcome, detail and number of returns for every sample.
TEST(HzdBasinSlice, ResultsDoNotDependOnThreads) {
  const auto one = studies::classify_hzd_slice(walker(), l1_star(), slice_options(1));
  const auto& two = slice();
  ASSERT_EQ(one.samples.size(), two.samples.size());
  for (std::size_t i = 0; i < one.samples.size(); ++i) {
    EXPECT_EQ(one.samples[i].l1, two.samples[i].l1);
    EXPECT_EQ(one.samples[i].offset, two.samples[i].offset);
    EXPECT_EQ(one.samples[i].label(), two.samples[i].label()) << i;
    EXPECT_EQ(one.samples[i].steps, two.samples[i].steps) << i;
  }
  EXPECT_EQ(one.converged, two.converged);
  EXPECT_EQ(one.fell, two.fell);
  EXPECT_EQ(one.l1_factor_extent, two.l1_factor_extent);
  EXPECT_EQ(one.offset_extent, two.offset_extent);
}

// (iv) Bad options and a bad L1* throw std::invalid_argument with "expected".
TEST(HzdBasinSlice, BadOptionsThrow) {
  auto expect_rejected = [](auto change) {
    studies::HzdSliceOptions o = slice_options(1);
    double l1 = l1_star();
    change(o, l1);
    try {
      (void)studies::classify_hzd_slice(walker(), l1, o);
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();
    }
  };
  expect_rejected([](auto& o, double&) { o.l1_factor_lo = 0.0; });
  expect_rejected([](auto& o, double&) { o.l1_factor_hi = o.l1_factor_lo; });
  expect_rejected([](auto& o, double&) { o.l1_factor_hi = INFINITY; });
  expect_rejected([](auto& o, double&) { o.offset_hi = o.offset_lo; });
  expect_rejected([](auto& o, double&) { o.offset_lo = NAN; });
  expect_rejected([](auto& o, double&) { o.l1_points = 1; });
  expect_rejected([](auto& o, double&) { o.offset_points = 1; });
  expect_rejected([](auto& o, double&) { o.joint = 4; });
  expect_rejected([](auto& o, double&) { o.joint = -1; });
  expect_rejected([](auto& o, double&) { o.max_steps = 0; });
  expect_rejected([](auto& o, double&) { o.tolerance = 0.0; });
  expect_rejected([](auto& o, double&) { o.contraction = 1.0; });
  expect_rejected([](auto& o, double&) { o.max_return_time = 0.0; });
  expect_rejected([](auto& o, double&) { o.threads = -1; });
  expect_rejected([](auto&, double& l1) { l1 = -l1; });  // the walkers' L1* is negative
  expect_rejected([](auto&, double& l1) { l1 = NAN; });
  studies::HzdSliceOptions bad_solver = slice_options(1);
  bad_solver.simulator.rtol = -1.0;
  EXPECT_THROW((void)studies::classify_hzd_slice(walker(), l1_star(), bad_solver), std::invalid_argument);
  EXPECT_THROW((void)studies::hzd_joint_velocity_direction(4), std::invalid_argument);
  EXPECT_NO_THROW(slice_options(1).validate());
}

}  // namespace
