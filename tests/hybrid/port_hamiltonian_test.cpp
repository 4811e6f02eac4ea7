// Port-Hamiltonian flows (issue #2): a driven, damped oscillator m q̈ + c q̇ + k q = u(t) in
// the form ẋ = (J − R)∇H + B u closes its energy balance H(t) − H(0) = ∫(yᵀu − ∇HᵀR∇H)dt.
#include "stride/hybrid/port_hamiltonian.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "test_support.hpp"

namespace stride::testing {
namespace {

using hybrid::MatOut;
using hybrid::VecOut;
using hybrid::VecRef;

constexpr double kMass = 2.0;
constexpr double kStiffness = 30.0;
constexpr double kDamping = 0.7;

hybrid::PortHamiltonianFlow oscillator() {
  hybrid::PortHamiltonianSpec s;
  s.dimension = 2;  // x = (q, p)
  s.inputs = 1;
  s.hamiltonian = [](double, VecRef x) { return x[1] * x[1] / (2 * kMass) + 0.5 * kStiffness * x[0] * x[0]; };
  s.gradient = [](double, VecRef x, VecOut g) { g << kStiffness * x[0], x[1] / kMass; };
  s.interconnection = [](double, VecRef, MatOut J) { J << 0, 1, -1, 0; };
  s.dissipation = [](double, VecRef, MatOut R) { R(1, 1) = kDamping; };
  s.input_matrix = [](double, VecRef, MatOut B) { B(1, 0) = 1.0; };
  s.input = [](double t, VecRef, VecOut u) { u[0] = 3.0 * std::sin(2.3 * t); };
  return hybrid::PortHamiltonianFlow(s);
}

class PortHamiltonian : public ::testing::TestWithParam<BackendCase> {};

TEST_P(PortHamiltonian, EnergyBalanceClosesTo1e8) {
  const auto ph = oscillator();
  hybrid::Mode m;
  m.name = "oscillator";
  m.dimension = 4;
  m.flow = ph.audited_flow();
  hybrid::Simulator sim(hybrid::HybridSystem({m}), options_for(GetParam(), 1e-11, 1e-13));
  const hybrid::Vector x0 = (hybrid::Vector(4) << 0.3, -0.2, 0.0, 0.0).finished();
  const auto r = sim.run(0, 0.0, x0, 10.0);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  const double h0 = ph.energy(0.0, x0.head(2));
  double max_port_work = 0.0;
  for (double t = 0.5; t <= 10.0; t += 0.5) {
    const hybrid::Vector x = r.trajectory.sample(t);
    const double balance = ph.energy(t, x.head(2)) - h0 - (x[2] - x[3]);
    EXPECT_NEAR(balance, 0.0, 1e-8) << "t = " << t;
    max_port_work = std::max(max_port_work, std::abs(x[2]));
  }
  EXPECT_GT(max_port_work, 0.1);  // the port really did work: the balance is not trivial
  EXPECT_GT(r.final_state[3], 0.0);
}

TEST_P(PortHamiltonian, FlowIsTheNewtonianOscillator) {
  const auto ph = oscillator();
  const hybrid::Vector x = (hybrid::Vector(2) << 0.3, -0.2).finished();
  hybrid::Vector dx(2);
  ph.evaluate(0.4, x, dx);
  const double u = 3.0 * std::sin(2.3 * 0.4);
  EXPECT_NEAR(dx[0], -0.2 / kMass, 1e-15);                                       // q̇ = p/m
  EXPECT_NEAR(dx[1], -kStiffness * 0.3 - kDamping * (-0.2 / kMass) + u, 1e-14);  // ṗ = −kq − cq̇ + u
  EXPECT_NEAR(ph.output(0.4, x)[0], -0.2 / kMass, 1e-15);                        // y = q̇
  EXPECT_NEAR(ph.port_power(0.4, x), u * (-0.2 / kMass), 1e-14);
  EXPECT_NEAR(ph.dissipated_power(0.4, x), kDamping * 0.01, 1e-15);
}

TEST(PortHamiltonianSpec, MissingPiecesAreRejected) {
  hybrid::PortHamiltonianSpec s;
  s.dimension = 2;
  EXPECT_THROW(hybrid::PortHamiltonianFlow{s}, std::invalid_argument);
  s.hamiltonian = [](double, VecRef) { return 0.0; };
  s.gradient = [](double, VecRef, VecOut) {};
  s.interconnection = [](double, VecRef, MatOut) {};
  s.inputs = 1;
  EXPECT_THROW(hybrid::PortHamiltonianFlow{s}, std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Backends, PortHamiltonian, ::testing::ValuesIn(all_backends()), BackendName());

}  // namespace
}  // namespace stride::testing
