#pragma once
// Helpers shared by the hybrid-core tests: the back ends every event test runs on.

#include <gtest/gtest.h>

#include <string>

#include "stride/hybrid/simulator.hpp"

namespace stride::testing {

/// A back-end configuration under test.
struct BackendCase {
  std::string label;
  hybrid::Backend backend;
  hybrid::CvodeMethod method;
  hybrid::OdeintStepper stepper;
};

inline std::vector<BackendCase> all_backends() {
  using hybrid::Backend;
  using hybrid::CvodeMethod;
  using hybrid::OdeintStepper;
  return {{"cvode_bdf", Backend::kCvode, CvodeMethod::kBdf, OdeintStepper::kDormandPrince5},
          {"cvode_adams", Backend::kCvode, CvodeMethod::kAdams, OdeintStepper::kDormandPrince5},
          {"odeint_dopri5", Backend::kOdeint, CvodeMethod::kBdf, OdeintStepper::kDormandPrince5},
          {"odeint_rosenbrock4", Backend::kOdeint, CvodeMethod::kBdf, OdeintStepper::kRosenbrock4}};
}

inline hybrid::SimulatorOptions options_for(const BackendCase& c, double rtol = 1e-10, double atol = 1e-12) {
  hybrid::SimulatorOptions o;
  o.backend = c.backend;
  o.cvode_method = c.method;
  o.odeint_stepper = c.stepper;
  o.rtol = rtol;
  o.atol = atol;
  return o;
}

struct BackendName {
  std::string operator()(const ::testing::TestParamInfo<BackendCase>& info) const { return info.param.label; }
};

/// A one-mode system of dimension n with flow `rhs` and the given guards.
inline hybrid::HybridSystem one_mode(int n, hybrid::RhsFunction rhs, std::vector<hybrid::Guard> guards) {
  hybrid::Mode m;
  m.name = "m";
  m.dimension = n;
  m.flow.rhs = std::move(rhs);
  m.guards = std::move(guards);
  return hybrid::HybridSystem({std::move(m)});
}

}  // namespace stride::testing
