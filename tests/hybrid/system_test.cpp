// HybridSystem validation, SimulatorOptions validation and the Simulator's ownership rules.
#include <gtest/gtest.h>

#include <stdexcept>
#include <type_traits>

#include "test_support.hpp"

namespace stride::testing {
namespace {

using hybrid::Guard;
using hybrid::HybridSystem;
using hybrid::Mode;
using hybrid::VecOut;
using hybrid::VecRef;

Mode simple_mode(const std::string& name, int n) {
  Mode m;
  m.name = name;
  m.dimension = n;
  m.flow.rhs = [](double, VecRef, VecOut dx) { dx.setZero(); };
  return m;
}

std::string error_of(const std::vector<Mode>& modes) {
  try {
    HybridSystem sys(modes);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(HybridSystem, RejectsMalformedModesWithClearMessages) {
  EXPECT_NE(error_of({}).find("at least one mode"), std::string::npos);
  EXPECT_NE(error_of({simple_mode("a", 0)}).find("positive dimension, got 0"), std::string::npos);
  EXPECT_NE(error_of({simple_mode("a", 1), simple_mode("a", 1)}).find("two modes are called 'a'"),
            std::string::npos);
  Mode no_flow = simple_mode("a", 1);
  no_flow.flow.rhs = nullptr;
  EXPECT_NE(error_of({no_flow}).find("has no flow"), std::string::npos);
  Mode bad_target = simple_mode("a", 1);
  Guard g;
  g.name = "g";
  g.function = [](double, VecRef x) { return x[0]; };
  g.target_mode = "zzz";
  bad_target.guards = {g};
  EXPECT_NE(error_of({bad_target}).find("unknown mode 'zzz'"), std::string::npos);
  Mode grow = simple_mode("a", 1);
  g.target_mode = "b";
  grow.guards = {g};
  EXPECT_NE(error_of({grow, simple_mode("b", 2)}).find("no reset but changes dimension"), std::string::npos);
  Mode no_function = simple_mode("a", 1);
  no_function.guards = {Guard{}};
  EXPECT_NE(error_of({no_function}).find("has no function"), std::string::npos);
}

TEST(HybridSystem, ResolvesNamesAndTargets) {
  Mode a = simple_mode("a", 1);
  Guard g;
  g.name = "to_b";
  g.function = [](double, VecRef x) { return x[0]; };
  g.target_mode = "b";
  a.guards = {g};
  HybridSystem sys({a, simple_mode("b", 1)});
  EXPECT_EQ(sys.num_modes(), 2);
  EXPECT_EQ(sys.mode_index("b"), 1);
  EXPECT_EQ(sys.target_of(0, 0), 1);
  EXPECT_EQ(sys.guard_index(0, "to_b"), 0);
  EXPECT_EQ(sys.guard_index(0, "nope"), -1);
  EXPECT_THROW((void)sys.mode_index("c"), std::invalid_argument);
  EXPECT_THROW((void)sys.mode(2), std::invalid_argument);
}

TEST(SimulatorOptions, ValidateRejectsNonsense) {
  hybrid::SimulatorOptions o;
  EXPECT_NO_THROW(o.validate());
  o.rtol = -1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.linear_solver = hybrid::LinearSolver::kBanded;
  EXPECT_THROW(o.validate(), std::invalid_argument);  // no bandwidths
  o.band_lower = o.band_upper = 1;
  EXPECT_NO_THROW(o.validate());
  o.cvode_method = hybrid::CvodeMethod::kAdams;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.zeno_event_count = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  // And the constructor validates.
  o = {};
  o.atol = std::nan("");
  EXPECT_THROW(hybrid::Simulator(HybridSystem({simple_mode("a", 1)}), o), std::invalid_argument);
}

TEST(Simulator, IsMoveOnlyAndReusable) {
  static_assert(!std::is_copy_constructible_v<hybrid::Simulator>);
  static_assert(!std::is_copy_assignable_v<hybrid::Simulator>);
  static_assert(std::is_nothrow_move_constructible_v<hybrid::Simulator>);
  Mode m = simple_mode("a", 1);
  m.flow.rhs = [](double, VecRef, VecOut dx) { dx[0] = 1.0; };
  hybrid::Simulator first(HybridSystem({m}));
  hybrid::Simulator moved(std::move(first));
  for (int i = 0; i < 3; ++i) {
    const auto r = moved.run(0, 0.0, hybrid::Vector::Zero(1), 2.0);
    ASSERT_TRUE(r.status.ok());
    EXPECT_NEAR(r.final_state[0], 2.0, 1e-9);
  }
  EXPECT_THROW((void)first.run(0, 0.0, hybrid::Vector::Zero(1), 1.0), std::invalid_argument);  // NOLINT
}

TEST(StopReason, HasStableNames) {
  EXPECT_EQ(hybrid::to_string(hybrid::StopReason::kZeno), "zeno");
  EXPECT_EQ(hybrid::to_string(hybrid::StopReason::kEndTime), "end_time");
  EXPECT_EQ(hybrid::to_string(hybrid::StopReason::kSolverFailure), "solver_failure");
}

}  // namespace
}  // namespace stride::testing
