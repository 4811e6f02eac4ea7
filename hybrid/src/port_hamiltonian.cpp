#include "stride/hybrid/port_hamiltonian.hpp"

#include <stdexcept>

namespace stride::hybrid {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("PortHamiltonianFlow: " + what);
}

}  // namespace

PortHamiltonianFlow::PortHamiltonianFlow(PortHamiltonianSpec spec) : spec_(std::move(spec)) {
  if (spec_.dimension <= 0) fail("expected a positive dimension, got " + std::to_string(spec_.dimension));
  if (spec_.inputs < 0) fail("expected a non-negative number of inputs, got " + std::to_string(spec_.inputs));
  if (!spec_.hamiltonian) fail("the Hamiltonian H is missing");
  if (!spec_.gradient) fail("the gradient of H is missing");
  if (!spec_.interconnection) fail("the interconnection matrix J is missing");
  if (spec_.inputs > 0 && (!spec_.input_matrix || !spec_.input)) {
    fail("with " + std::to_string(spec_.inputs) + " inputs, B(x) and u(t, x) are required");
  }
}

void PortHamiltonianFlow::evaluate(double t, VecRef x, VecOut dx) const {
  const int n = spec_.dimension;
  Vector grad = Vector::Zero(n);
  spec_.gradient(t, x, grad);
  Matrix jr = Matrix::Zero(n, n);
  spec_.interconnection(t, x, jr);
  if (spec_.dissipation) {
    Matrix r = Matrix::Zero(n, n);
    spec_.dissipation(t, x, r);
    jr -= r;
  }
  dx = jr * grad;
  if (spec_.inputs > 0) {
    Matrix b = Matrix::Zero(n, spec_.inputs);
    spec_.input_matrix(t, x, b);
    Vector u = Vector::Zero(spec_.inputs);
    spec_.input(t, x, u);
    dx += b * u;
  }
}

Flow PortHamiltonianFlow::flow() const {
  Flow f;
  f.rhs = [self = *this](double t, VecRef x, VecOut dx) { self.evaluate(t, x, dx); };
  return f;
}

Flow PortHamiltonianFlow::audited_flow() const {
  Flow f;
  const int n = spec_.dimension;
  f.rhs = [self = *this, n](double t, VecRef x, VecOut dx) {
    const auto xs = x.head(n);
    self.evaluate(t, xs, dx.head(n));
    dx[n] = self.port_power(t, xs);
    dx[n + 1] = self.dissipated_power(t, xs);
  };
  return f;
}

double PortHamiltonianFlow::energy(double t, VecRef x) const { return spec_.hamiltonian(t, x); }

Vector PortHamiltonianFlow::output(double t, VecRef x) const {
  Vector y = Vector::Zero(spec_.inputs);
  if (spec_.inputs == 0) return y;
  Vector grad = Vector::Zero(spec_.dimension);
  spec_.gradient(t, x, grad);
  Matrix b = Matrix::Zero(spec_.dimension, spec_.inputs);
  spec_.input_matrix(t, x, b);
  y = b.transpose() * grad;
  return y;
}

Vector PortHamiltonianFlow::input(double t, VecRef x) const {
  Vector u = Vector::Zero(spec_.inputs);
  if (spec_.inputs > 0) spec_.input(t, x, u);
  return u;
}

double PortHamiltonianFlow::port_power(double t, VecRef x) const {
  if (spec_.inputs == 0) return 0.0;
  return output(t, x).dot(input(t, x));
}

double PortHamiltonianFlow::dissipated_power(double t, VecRef x) const {
  if (!spec_.dissipation) return 0.0;
  const int n = spec_.dimension;
  Vector grad = Vector::Zero(n);
  spec_.gradient(t, x, grad);
  Matrix r = Matrix::Zero(n, n);
  spec_.dissipation(t, x, r);
  return grad.dot(r * grad);
}

}  // namespace stride::hybrid
