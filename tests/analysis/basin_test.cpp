// Basins of attraction (issue #3): the rimless wheel's basin along the pre-impact speed line
// against its closed-form lower bound, classification counts on slices with falls, thread-count
// determinism, and resume after SIGKILL from a checkpoint file.
#include "stride/analysis/basin.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>

#include "stride/models/classic/bouncing_ball.hpp"
#include "stride/models/classic/rimless_wheel.hpp"

namespace stride::testing {
namespace {

using analysis::BasinOptions;
using analysis::BasinSample;
using analysis::BasinSampling;
using analysis::SampleClass;
using hybrid::VecOut;
using hybrid::VecRef;
using hybrid::Vector;

// --- The rimless wheel's analytic basin ------------------------------------------------------
// State (θ, θ̇) of the stance spoke, θ̈ = (g/l) sin θ; the section is the impact θ⁻ = γ + α
// (α = π/n), whose chart coordinate is the pre-impact speed ω⁻. The impact sets θ⁺ = γ − α and
// ω⁺ = cos(2α) ω⁻ (angular momentum about the new contact). The stance energy
// E = ½ θ̇² + (g/l) cos θ is conserved, so the wheel gets over the top θ = 0 (and then reaches
// the next impact, where ω⁻ is larger than it was at γ − α) iff ½ ω⁺² + (g/l) cos(γ − α) > g/l,
// i.e. ω⁺ > sqrt(2 (g/l) (1 − cos(γ − α))); otherwise it stops, rolls back through γ − α and
// the failure guard "roll_back" fires. Over the top, the step-to-step map
// ω⁻² ↦ cos²(2α) ω⁻² + 4 (g/l) sin α sin γ (Coleman, Chatterjee & Ruina 1997, eq. (4);
// McGeer 1990) is a contraction of ω⁻² onto its fixed point with no upper limit, so the
// basin on the section is exactly ω⁻ > lo = sqrt(2 (g/l) (1 − cos(γ − α))) / cos(2α).
double rimless_basin_lower_bound(const models::RimlessWheelParams& p) {
  const double a = p.half_angle();
  return std::sqrt(2.0 * p.gravity / p.length * (1.0 - std::cos(p.slope - a))) / std::cos(2.0 * a);
}

Vector rimless_orbit(const models::RimlessWheelParams& p) {
  return Vector{{p.slope + p.half_angle(), models::rimless_wheel_fixed_point(p)}};
}

analysis::PoincareOptions wheel_poincare() {
  analysis::PoincareOptions o;
  o.failure_guards = {"roll_back"};
  o.max_time = 20.0;
  return o;
}

analysis::PoincareMapFactory rimless_factory(const models::RimlessWheelParams& p) {
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_rimless_wheel(p));
  return analysis::make_map_factory(sys, analysis::Section::event("stance", "impact"), wheel_poincare());
}

BasinOptions speed_line(double lower, double upper, int resolution) {
  BasinOptions o;
  o.sampling = BasinSampling::kGrid;
  o.axes = {0};
  o.lower = {lower};
  o.upper = {upper};
  o.resolution = {resolution};
  o.max_steps = 60;
  o.tolerance = 1e-6;
  return o;
}

TEST(RimlessWheelBasin, SpeedLineMatchesTheAnalyticBasin) {
  const models::RimlessWheelParams p;  // 8 spokes, γ = 0.08
  const double lo_exact = rimless_basin_lower_bound(p);
  const double w_star = models::rimless_wheel_fixed_point(p);
  ASSERT_LT(lo_exact, w_star);
  const BasinOptions o = speed_line(0.0, 4.0, 201);  // h = 0.02
  const double h = 0.02;
  const auto r = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
  ASSERT_EQ(r.samples.size(), 201u);
  ASSERT_TRUE(r.extent.valid);
  EXPECT_EQ(r.extent.axis, 0);
  EXPECT_DOUBLE_EQ(r.extent.orbit, w_star);
  // lo is the first converged grid point: within one grid step above the analytic bound, and
  // the grid point below it is outside the basin.
  EXPECT_GE(r.extent.lo, lo_exact);
  EXPECT_LT(r.extent.lo - lo_exact, h + 1e-12);
  EXPECT_LT(r.extent.lo_outer, lo_exact);
  EXPECT_NEAR(r.extent.lo_outer, r.extent.lo - h, 1e-12);
  // No upper limit: converged up to the end of the range.
  EXPECT_DOUBLE_EQ(r.extent.hi, 4.0);
  EXPECT_TRUE(std::isnan(r.extent.hi_outer));
  EXPECT_NEAR(r.extent.relative_size, (4.0 - r.extent.lo) / w_star, 1e-15);
  // Every grid point below lo falls (rolls back), every one above converges: counts exact.
  long below = 0;
  for (int k = 0; k < 201; ++k) below += (k * h < lo_exact) ? 1 : 0;
  EXPECT_EQ(r.count(SampleClass::kFell), below);
  EXPECT_EQ(r.count(SampleClass::kConverged), 201 - below);
  EXPECT_NEAR(r.basin_fraction, (201.0 - below) / 201.0, 1e-15);
  EXPECT_EQ(r.resumed, 0);
  EXPECT_EQ(r.computed, 201);
  // Steps to converge against the closed-form map iterated to the same tolerance (±1 step: the
  // numerical map differs from the closed form by ~1e-8, the tolerance is 1e-6).
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const double w0 = r.points(static_cast<Eigen::Index>(i), 0);
    const BasinSample& s = r.samples[i];
    if (w0 < lo_exact) {
      EXPECT_EQ(s.result, SampleClass::kFell) << "w0 = " << w0;
      EXPECT_EQ(s.steps, 1) << "falls in the first step, w0 = " << w0;
      continue;
    }
    ASSERT_EQ(s.result, SampleClass::kConverged) << "w0 = " << w0;
    int k = 0;
    for (double w = w0; std::abs(w - w_star) > o.tolerance; ++k) w = models::rimless_wheel_step(p, w);
    EXPECT_LE(std::abs(s.steps - k), 1) << "w0 = " << w0;
    EXPECT_LE(s.distance, o.tolerance);
  }
}

// --- A wheel with a second section coordinate: (θ, θ̇, y), ẏ = −y, y kept by the impact ----
// The chart is (θ̇⁻, y⁻); y only decays, so the basin is the strip θ̇⁻ > lo of the wheel.
std::shared_ptr<const hybrid::HybridSystem> wheel_with_decay(const models::RimlessWheelParams& p) {
  const hybrid::HybridSystem wheel = models::make_rimless_wheel(p);
  hybrid::Mode m = wheel.mode(0);
  const hybrid::Flow base = m.flow;
  m.dimension = 3;
  m.flow = hybrid::Flow{};
  m.flow.rhs = [base](double t, VecRef x, VecOut dx) {
    Vector d(2);
    base.rhs(t, x.head(2), d);
    dx << d[0], d[1], -x[2];
  };
  for (hybrid::Guard& g : m.guards) {
    const auto f = g.function;
    const auto reset = g.reset;
    g.function = [f](double t, VecRef x) { return f(t, x.head(2)); };
    g.gradient = [](double, VecRef, VecOut out) { out << 1.0, 0.0, 0.0; };
    g.reset_jacobian = nullptr;
    if (reset) {
      g.reset = [reset](double t, VecRef x) {
        const Vector r = reset(t, x.head(2));
        return Vector{{r[0], r[1], x[2]}};
      };
    }
  }
  return std::make_shared<const hybrid::HybridSystem>(std::vector<hybrid::Mode>{m});
}

analysis::PoincareMapFactory decay_factory(const models::RimlessWheelParams& p) {
  return analysis::make_map_factory(wheel_with_decay(p), analysis::Section::event("stance", "impact"),
                                    wheel_poincare());
}

Vector decay_orbit(const models::RimlessWheelParams& p) {
  return Vector{{p.slope + p.half_angle(), models::rimless_wheel_fixed_point(p), 0.0}};
}

TEST(RimlessWheelBasin, SliceWithFallsHasTheAnalyticCounts) {
  const models::RimlessWheelParams p;
  const double lo_exact = rimless_basin_lower_bound(p);
  BasinOptions o;
  o.axes = {0, 1};  // (θ̇⁻, y⁻)
  o.lower = {0.5, -1.0};
  o.upper = {2.5, 1.0};
  o.resolution = {11, 5};  // θ̇⁻ step 0.2: 0.5, 0.7, ..., 2.5
  o.max_steps = 60;
  const auto r = analysis::basin_of_attraction(decay_factory(p), decay_orbit(p), o);
  ASSERT_EQ(r.samples.size(), 55u);
  long fell_expected = 0;
  for (Eigen::Index i = 0; i < r.points.rows(); ++i) {
    const double w0 = r.points(i, 0);
    const bool inside = w0 > lo_exact;
    fell_expected += inside ? 0 : 1;
    EXPECT_EQ(r.samples[static_cast<size_t>(i)].result, inside ? SampleClass::kConverged : SampleClass::kFell)
        << "sample " << i << " at (" << w0 << ", " << r.points(i, 1) << ")";
  }
  EXPECT_EQ(fell_expected, 5 * 5);  // θ̇⁻ = 0.5 ... 1.3 fall, 1.5 ... 2.5 converge
  EXPECT_EQ(r.count(SampleClass::kFell), fell_expected);
  EXPECT_EQ(r.count(SampleClass::kConverged), 55 - fell_expected);
  EXPECT_NEAR(r.basin_fraction, 30.0 / 55.0, 1e-15);
  // Row-major grid: the last axis varies fastest.
  EXPECT_EQ(r.points(0, 0), 0.5);
  EXPECT_EQ(r.points(1, 1), -0.5);
  EXPECT_DOUBLE_EQ(r.points(5, 0), 0.7);
  // The extent along θ̇⁻ on the grid line y = 0 (through the orbit).
  ASSERT_TRUE(r.extent.valid);
  EXPECT_EQ(r.extent.offset, 0.0);
  EXPECT_EQ(r.extent.line_samples, 11);
  EXPECT_NEAR(r.extent.lo, 1.5, 1e-12);
  EXPECT_NEAR(r.extent.lo_outer, 1.3, 1e-12);
  EXPECT_EQ(r.extent.hi, 2.5);
}

TEST(BasinClasses, NotConvergedDivergedZenoAndOffSection) {
  const models::RimlessWheelParams p;
  // Too few steps from far away: not_converged; a divergence bound: no_return.
  BasinOptions o = speed_line(3.0, 4.0, 3);
  o.max_steps = 3;
  auto r = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
  EXPECT_EQ(r.count(SampleClass::kNotConverged), 3);
  EXPECT_EQ(r.samples[0].steps, 3);
  o.max_steps = 60;
  o.divergence_bound = 1.0;  // ω⁻ = 4 maps to sqrt(0.5·16 + 1.2) = 3.03, 1.48 from ω* = 1.55
  r = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
  EXPECT_EQ(r.samples[2].result, SampleClass::kNoReturn);
  EXPECT_EQ(r.samples[2].steps, 1);
  EXPECT_EQ(r.samples[0].result, SampleClass::kConverged);  // ω⁻ = 3 maps to 2.34: within the bound

  // The bouncing ball (e = 0.5) with the section "height 0.5, rising": from there at speed v
  // the ball comes back above 0.5 only if e² (v² + 2 g·0.5) > 2 g·0.5, i.e. v > sqrt(3 g) = 5.4;
  // slower, its impacts accumulate (Zeno) below the section, within the first return.
  models::BouncingBallParams bp;
  bp.restitution = 0.5;
  auto ball = std::make_shared<const hybrid::HybridSystem>(models::make_bouncing_ball(bp));
  analysis::Section half = analysis::Section::hypersurface(
      "flight", [](double, VecRef x) { return x[0] - 0.5; }, hybrid::Crossing::kRising);
  BasinOptions zo = speed_line(1.0, 3.0, 3);
  zo.max_steps = 2;
  r = analysis::basin_of_attraction(analysis::make_map_factory(ball, half, {}), Vector{{0.5, 6.0}}, zo);
  EXPECT_EQ(r.count(SampleClass::kZeno), 3);
  EXPECT_EQ(r.samples[0].steps, 1);

  // A hypersurface that the chart cannot reach for some samples: h = θ̇² − 1 + (θ − 0.5)² on a
  // free pendulum, charted by θ̇ with θ solved for: |θ̇| > 1 has no solution.
  hybrid::Mode m;
  m.name = "swing";
  m.dimension = 2;
  m.flow.rhs = [](double, VecRef x, VecOut dx) { dx << x[1], -std::sin(x[0]); };
  auto pend = std::make_shared<const hybrid::HybridSystem>(std::vector<hybrid::Mode>{m});
  analysis::Section s;
  s.mode = "swing";
  s.surface = [](double, VecRef x) { return x[1] * x[1] - 1.0 + (x[0] - 0.5) * (x[0] - 0.5); };
  s.direction = hybrid::Crossing::kEither;
  s.chart_drop = 0;
  BasinOptions so = speed_line(1.5, 2.0, 2);
  so.max_steps = 1;
  r = analysis::basin_of_attraction(analysis::make_map_factory(pend, s, {}), Vector{{1.5, 0.0}}, so);
  EXPECT_EQ(r.count(SampleClass::kOffSection), 2);
  EXPECT_EQ(r.samples[0].steps, 0);
  EXPECT_FALSE(r.extent.valid);
}

TEST(BasinOptions, ValidateAndMisuse) {
  BasinOptions o = speed_line(0.0, 1.0, 3);
  o.resolution = {1};
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = speed_line(1.0, 0.0, 3);
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = speed_line(0.0, 1.0, 3);
  o.axes = {0, 0};
  o.lower = {0, 0};
  o.upper = {1, 1};
  o.resolution = {2, 2};
  EXPECT_THROW(o.validate(), std::invalid_argument);
  const models::RimlessWheelParams p;
  o = speed_line(0.0, 1.0, 3);
  o.axes = {1};  // the wheel's chart has one coordinate
  EXPECT_THROW(analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o), std::invalid_argument);
  o.axes = {0};
  EXPECT_THROW(analysis::basin_of_attraction(rimless_factory(p), Vector{{0.1, 1.5}}, o),  // off the section
               std::invalid_argument);
  EXPECT_THROW(analysis::evaluate_basin_samples(rimless_factory(p), rimless_orbit(p), o, {3}),
               std::invalid_argument);
}

TEST(BasinSampling, RandomAndHaltonAreDeterministicAndInTheBox) {
  BasinOptions o;
  o.axes = {0, 1};
  o.lower = {-1.0, 2.0};
  o.upper = {1.0, 3.0};
  o.samples = 64;
  o.sampling = BasinSampling::kRandom;
  o.seed = 7;
  const auto a = analysis::basin_sample_points(o);
  EXPECT_EQ(a, analysis::basin_sample_points(o));
  o.seed = 8;
  EXPECT_NE(a, analysis::basin_sample_points(o));
  EXPECT_GE(a.col(0).minCoeff(), -1.0);
  EXPECT_LT(a.col(0).maxCoeff(), 1.0);
  EXPECT_GE(a.col(1).minCoeff(), 2.0);
  EXPECT_LT(a.col(1).maxCoeff(), 3.0);
  o.sampling = BasinSampling::kHalton;
  const auto h = analysis::basin_sample_points(o);
  // Halton in bases 2 and 3 from index 1: (1/2, 1/3), (1/4, 2/3), (3/4, 1/9), ...
  EXPECT_DOUBLE_EQ(h(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(h(0, 1), 2.0 + 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(h(1, 0), -0.5);
  EXPECT_DOUBLE_EQ(h(2, 1), 2.0 + 1.0 / 9.0);
}

bool bit_identical(const std::vector<BasinSample>& a, const std::vector<BasinSample>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].result != b[i].result || a[i].steps != b[i].steps ||
        std::memcmp(&a[i].distance, &b[i].distance, sizeof(double)) != 0)
      return false;
  }
  return true;
}

TEST(BasinThreads, ResultIsBitIdenticalForOneTwoAndThreeThreads) {
  const models::RimlessWheelParams p;
  BasinOptions o;
  o.sampling = BasinSampling::kHalton;
  o.axes = {0, 1};
  o.lower = {0.8, -0.5};
  o.upper = {3.0, 0.5};
  o.samples = 90;
  o.max_steps = 40;
  std::vector<analysis::BasinResult> runs;
  for (const int threads : {1, 2, 3}) {
    o.threads = threads;
    runs.push_back(analysis::basin_of_attraction(decay_factory(p), decay_orbit(p), o));
  }
  EXPECT_GT(runs[0].count(SampleClass::kConverged), 0);
  EXPECT_GT(runs[0].count(SampleClass::kFell), 0);
  for (size_t k = 1; k < runs.size(); ++k) {
    EXPECT_TRUE(bit_identical(runs[0].samples, runs[k].samples)) << "threads " << k + 1;
    EXPECT_EQ(runs[0].counts, runs[k].counts);
    EXPECT_EQ(runs[0].points, runs[k].points);
  }
  // Any split of the samples gives the same outcomes (the hook MPI ranks use): odd and even.
  std::vector<long> even, odd;
  for (long i = 0; i < 90; ++i) (i % 2 ? odd : even).push_back(i);
  o.threads = 2;
  const auto e = analysis::evaluate_basin_samples(decay_factory(p), decay_orbit(p), o, even);
  const auto d = analysis::evaluate_basin_samples(decay_factory(p), decay_orbit(p), o, odd);
  std::vector<BasinSample> merged(90);
  for (size_t j = 0; j < even.size(); ++j) merged[static_cast<size_t>(even[j])] = e[j];
  for (size_t j = 0; j < odd.size(); ++j) merged[static_cast<size_t>(odd[j])] = d[j];
  EXPECT_TRUE(bit_identical(runs[0].samples, merged));
}

// --- Checkpoints -----------------------------------------------------------------------------
std::filesystem::path temp_path(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("stride_basin_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

long count_lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  long n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

// The wheel with a flow that sleeps 20 µs per call: the same numbers, ~50 times slower, so
// that the run to be killed is still going when the test kills it.
analysis::PoincareMapFactory slow_rimless_factory(const models::RimlessWheelParams& p) {
  std::vector<hybrid::Mode> modes = models::make_rimless_wheel(p).modes();
  const auto rhs = modes[0].flow.rhs;
  modes[0].flow.rhs = [rhs](double t, VecRef x, VecOut dx) {
    std::this_thread::sleep_for(std::chrono::microseconds(20));
    rhs(t, x, dx);
  };
  return analysis::make_map_factory(std::make_shared<const hybrid::HybridSystem>(std::move(modes)),
                                    analysis::Section::event("stance", "impact"), wheel_poincare());
}

TEST(BasinCheckpoint, ResumeAfterSigkillEqualsAnUninterruptedRun) {
  const models::RimlessWheelParams p;
  BasinOptions o = speed_line(0.3, 4.0, 371);
  o.threads = 2;
  o.checkpoint_tag = "rimless default";
  const auto reference = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
  const long total = o.sample_count();

  o.checkpoint = temp_path("resume.ckpt");
  std::filesystem::remove(o.checkpoint);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the run to be killed; never returns into GoogleTest
    try {
      analysis::basin_of_attraction(slow_rimless_factory(p), rimless_orbit(p), o);
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  // Kill it once some samples are in the checkpoint (header + >= 40 lines).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  long lines = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    lines = std::filesystem::exists(o.checkpoint) ? count_lines(o.checkpoint) : 0;
    if (lines >= 41) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the child finished before the kill";
  const long finished = count_lines(o.checkpoint) - 1;
  ASSERT_GE(finished, 40);
  ASSERT_LT(finished, total) << "the kill came too late to test resuming";

  // Restart with one thread (the thread count is not part of the run's identity).
  o.threads = 1;
  const auto resumed = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
  EXPECT_EQ(resumed.resumed, finished);  // no finished sample lost or recomputed
  EXPECT_EQ(resumed.computed, total - finished);
  EXPECT_TRUE(bit_identical(resumed.samples, reference.samples));
  EXPECT_EQ(resumed.counts, reference.counts);
  EXPECT_EQ(resumed.extent.lo, reference.extent.lo);
  // Every sample appears exactly once in the checkpoint.
  std::ifstream in(o.checkpoint);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("stride-basin-checkpoint 1 hash=", 0), 0u) << line;
  std::set<long> seen;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    long index = -1;
    fields >> index;
    EXPECT_TRUE(seen.insert(index).second) << "sample " << index << " twice";
  }
  EXPECT_EQ(static_cast<long>(seen.size()), total);
  // A third run computes nothing.
  const auto again = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
  EXPECT_EQ(again.resumed, total);
  EXPECT_EQ(again.computed, 0);
  EXPECT_TRUE(bit_identical(again.samples, reference.samples));
  std::filesystem::remove_all(o.checkpoint.parent_path());
}

TEST(BasinCheckpoint, TornLastLineIsDroppedAndOtherRunsAreRefused) {
  const models::RimlessWheelParams p;
  BasinOptions o = speed_line(1.0, 3.0, 21);
  o.checkpoint = temp_path("torn.ckpt");
  std::filesystem::remove(o.checkpoint);
  const auto full = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
  EXPECT_EQ(full.computed, 21);
  // Keep the header and 5 lines, then half a line, as a kill in the middle of a write would.
  std::vector<std::string> lines;
  {
    std::ifstream in(o.checkpoint);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  ASSERT_EQ(lines.size(), 22u);
  {
    std::ofstream out(o.checkpoint, std::ios::trunc);
    for (int i = 0; i < 6; ++i) out << lines[static_cast<size_t>(i)] << "\n";
    out << lines[6].substr(0, 4);
  }
  const auto resumed = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
  EXPECT_EQ(resumed.resumed, 5);
  EXPECT_TRUE(bit_identical(resumed.samples, full.samples));
  EXPECT_EQ(count_lines(o.checkpoint), 22);

  // Different options (tolerance), a different tag, a different orbit: refused, file untouched.
  const auto before = std::filesystem::file_size(o.checkpoint);
  BasinOptions other = o;
  other.tolerance = 1e-7;
  try {
    analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), other);
    ADD_FAILURE() << "a checkpoint of another run was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("belongs to a different basin run"), std::string::npos) << e.what();
  }
  other = o;
  other.checkpoint_tag = "slope = 0.1";
  EXPECT_THROW(analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), other),
               std::runtime_error);
  models::RimlessWheelParams steeper;
  steeper.slope = 0.1;
  EXPECT_THROW(analysis::basin_of_attraction(rimless_factory(steeper), rimless_orbit(steeper), o),
               std::runtime_error);
  EXPECT_EQ(std::filesystem::file_size(o.checkpoint), before);
  // Not a checkpoint at all.
  {
    std::ofstream out(o.checkpoint, std::ios::trunc);
    out << "index,theta_dot,class\n";
  }
  try {
    analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), o);
    ADD_FAILURE() << "a foreign file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is not a stride basin checkpoint"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(o.checkpoint.parent_path());
}

// --- Progress reports --------------------------------------------------------------------------
// on_progress is called from the calling thread only, with done never decreasing, and exactly
// once at the end with done == total == the number of samples and finished set — on one and
// on two threads (the slow wheel makes the run last long enough for reports while it works).
TEST(BasinProgress, ReportsFromTheCallingThreadEndWithDoneEqualTotal) {
  const models::RimlessWheelParams p;
  for (const int threads : {1, 2}) {
    BasinOptions o = speed_line(0.0, 4.0, 24);
    o.threads = threads;
    o.progress_interval = 0.005;
    std::vector<analysis::BasinProgress> reports;
    std::vector<std::thread::id> callers;
    o.on_progress = [&](const analysis::BasinProgress& r) {
      reports.push_back(r);
      callers.push_back(std::this_thread::get_id());
    };
    const auto r = analysis::basin_of_attraction(slow_rimless_factory(p), rimless_orbit(p), o);
    ASSERT_FALSE(reports.empty());
    const analysis::BasinProgress& last = reports.back();
    EXPECT_TRUE(last.finished);
    EXPECT_EQ(last.done, 24);
    EXPECT_EQ(last.total, 24);
    EXPECT_GT(last.rate, 0.0);
    EXPECT_NEAR(last.rate, 24.0 / last.elapsed_seconds, 1e-9 * last.rate);
    EXPECT_EQ(r.computed, 24);
    for (size_t k = 0; k < reports.size(); ++k) {
      EXPECT_EQ(callers[k], std::this_thread::get_id()) << "report " << k;
      EXPECT_EQ(reports[k].finished, k + 1 == reports.size()) << "report " << k;
      EXPECT_LE(reports[k].done, reports[k].total);
      if (k > 0) {
        EXPECT_GE(reports[k].done, reports[k - 1].done);
        EXPECT_GE(reports[k].elapsed_seconds, reports[k - 1].elapsed_seconds);
      }
    }
    EXPECT_GT(reports.size(), 1u) << "threads " << threads << ": no report while running";
  }
  BasinOptions bad = speed_line(0.0, 4.0, 3);
  bad.progress_interval = -1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(BasinCsv, OneRowPerSample) {
  const models::RimlessWheelParams p;
  const auto r = analysis::basin_of_attraction(rimless_factory(p), rimless_orbit(p), speed_line(1.0, 2.0, 3));
  const auto path = temp_path("basin.csv");
  analysis::write_basin_csv(r, path, {"theta_dot"});
  std::ifstream in(path);
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(header, "index,theta_dot,class,steps,distance");
  std::getline(in, row);
  EXPECT_EQ(row.rfind("0,1,fell,1,", 0), 0u) << row;
  std::getline(in, row);
  EXPECT_EQ(row.rfind("1,1.5,converged,", 0), 0u) << row;
  std::filesystem::remove_all(path.parent_path());
}

}  // namespace
}  // namespace stride::testing
