// Forward-mode AD (Eigen AutoDiff) for models written as templates: the Jacobians equal the
// hand-derived ones, and the variational monodromy built on them matches the closed form.
#include "stride/hybrid/autodiff.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stride/analysis/periodic_orbit.hpp"
#include "stride/models/classic/rimless_wheel.hpp"

namespace stride::testing {
namespace {

using hybrid::VectorT;

// The rimless wheel of models/classic, written once for any scalar type.
struct WheelFlow {
  double w2;
  template <class T>
  void operator()(T, const VectorT<T>& x, VectorT<T>& dx) const {
    using std::sin;
    dx[0] = x[1];
    dx[1] = w2 * sin(x[0]);
  }
};
struct WheelGuard {
  double level;
  template <class T>
  T operator()(T, const VectorT<T>& x) const {
    return x[0] - level;
  }
};
struct WheelReset {
  double a;
  template <class T>
  VectorT<T> operator()(T, const VectorT<T>& x) const {
    VectorT<T> y(2);
    y[0] = x[0] - 2.0 * a;
    y[1] = std::cos(2.0 * a) * x[1];
    return y;
  }
};

TEST(AutoDiff, JacobiansMatchHandDerivedOnes) {
  const auto flow = hybrid::autodiff_flow(WheelFlow{9.81}, 2);
  hybrid::Matrix j = hybrid::Matrix::Zero(2, 2);
  flow.jacobian(0.0, hybrid::Vector{{0.3, -1.2}}, j);
  EXPECT_DOUBLE_EQ(j(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(j(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(j(1, 0), 9.81 * std::cos(0.3));
  EXPECT_DOUBLE_EQ(j(1, 1), 0.0);
  hybrid::Guard g;
  hybrid::set_autodiff_guard(g, WheelGuard{0.5});
  hybrid::set_autodiff_reset(g, WheelReset{0.4});
  hybrid::Vector grad(2);
  g.gradient(0.0, hybrid::Vector{{0.3, -1.2}}, grad);
  EXPECT_EQ(grad, (hybrid::Vector{{1.0, 0.0}}));
  hybrid::Matrix rj = hybrid::Matrix::Zero(2, 2);
  g.reset_jacobian(0.0, hybrid::Vector{{0.3, -1.2}}, rj);
  EXPECT_DOUBLE_EQ(rj(1, 1), std::cos(0.8));
  EXPECT_DOUBLE_EQ(g.function(0.0, hybrid::Vector{{0.3, -1.2}}), -0.2);
}

TEST(AutoDiff, VariationalMonodromyOfTheTemplatedWheel) {
  models::RimlessWheelParams p;
  const double a = p.half_angle();
  hybrid::Mode m;
  m.name = "stance";
  m.dimension = 2;
  m.flow = hybrid::autodiff_flow(WheelFlow{p.gravity / p.length}, 2);
  hybrid::Guard impact;
  impact.name = "impact";
  impact.direction = hybrid::Crossing::kRising;
  hybrid::set_autodiff_guard(impact, WheelGuard{p.slope + a});
  hybrid::set_autodiff_reset(impact, WheelReset{a});
  m.guards = {impact};
  auto sys = std::make_shared<const hybrid::HybridSystem>(hybrid::HybridSystem({m}));
  analysis::PoincareOptions o;
  o.simulator.rtol = 1e-12;
  o.simulator.atol = 1e-13;
  analysis::PoincareMap map(sys, analysis::Section::event("stance", "impact"), o);
  const auto orbit = analysis::find_periodic_orbit(map, hybrid::Vector{{p.slope + a, 1.9}});
  ASSERT_TRUE(orbit.converged) << orbit.reason;
  EXPECT_NEAR(orbit.state[1], models::rimless_wheel_fixed_point(p), 1e-9);
  EXPECT_NEAR(orbit.monodromy(0, 0), models::rimless_wheel_multiplier(p), 1e-9);
}

}  // namespace
}  // namespace stride::testing
