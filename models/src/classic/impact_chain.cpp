#include "stride/models/classic/impact_chain.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace stride::models {

const ParameterSchema<ImpactChainParams>& impact_chain_schema() {
  using P = ImpactChainParams;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("impact chain")
          .count("balls", &P::balls, "", "N, number of balls", 2, 1000000)
          .real("mass", &P::mass, "kg", "m, mass of each ball", kPositive, kInfinity)
          .real("k_anchor", &P::k_anchor, "N/m", "spring from each ball to its rest position", 0.0, kInfinity)
          .real("k_coupling", &P::k_coupling, "N/m", "spring between neighbouring balls", 0.0, kInfinity)
          .real("damping", &P::damping, "N s/m", "c, damper to the rest position", 0.0, kInfinity)
          .real("restitution", &P::restitution, "", "e of the ball-ball collisions", 0.0, 1.0)
          .real("gap", &P::gap, "m", "rest distance between neighbouring surfaces", kPositive, kInfinity)
          .real("kick", &P::kick, "m/s", "initial velocity of ball 0", -kInfinity, kInfinity)
          .real("amplitude", &P::amplitude, "m", "A: initial u_i = A sin(1.7 i), |A| < gap / 2", -kInfinity,
                kInfinity);
  return schema;
}

void ImpactChainParams::validate() const {
  impact_chain_schema().check(*this);
  if (std::abs(amplitude) >= 0.5 * gap)
    throw std::invalid_argument("impact chain: |amplitude| must be < gap / 2, got " +
                                std::to_string(amplitude));
}

hybrid::HybridSystem make_impact_chain(const ImpactChainParams& p) {
  p.validate();
  const int nb = p.balls;
  const int n = 2 * nb;
  hybrid::Mode mode;
  mode.name = "chain";
  mode.dimension = n;
  const double ka = p.k_anchor / p.mass;
  const double kc = p.k_coupling / p.mass;
  const double c = p.damping / p.mass;
  mode.flow.rhs = [nb, ka, kc, c](double, hybrid::VecRef x, hybrid::VecOut dx) {
    for (int i = 0; i < nb; ++i) {
      const double u = x[2 * i];
      const double v = x[2 * i + 1];
      double a = -ka * u - c * v;
      if (i > 0) a += kc * (x[2 * i - 2] - u);
      if (i + 1 < nb) a += kc * (x[2 * i + 2] - u);
      dx[2 * i] = v;
      dx[2 * i + 1] = a;
    }
  };
  // Entries of ∂f/∂x, as (row, col, value) — shared by the dense and sparse forms.
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < nb; ++i) {
    const int neighbours = (i > 0 ? 1 : 0) + (i + 1 < nb ? 1 : 0);
    entries.emplace_back(2 * i, 2 * i + 1, 1.0);
    entries.emplace_back(2 * i + 1, 2 * i, -ka - kc * neighbours);
    entries.emplace_back(2 * i + 1, 2 * i + 1, -c);
    if (i > 0) entries.emplace_back(2 * i + 1, 2 * i - 2, kc);
    if (i + 1 < nb) entries.emplace_back(2 * i + 1, 2 * i + 2, kc);
  }
  hybrid::SparseMatrix jac(n, n);
  jac.setFromTriplets(entries.begin(), entries.end());
  jac.makeCompressed();
  mode.flow.sparsity = jac;
  mode.flow.jacobian = [jac](double, hybrid::VecRef, hybrid::MatOut out) { out = hybrid::Matrix(jac); };
  mode.flow.sparse_jacobian = [jac](double, hybrid::VecRef, hybrid::SparseMatrix& out) { out = jac; };

  const double e = p.restitution;
  const double gap = p.gap;
  for (int i = 0; i + 1 < nb; ++i) {
    hybrid::Guard contact;
    contact.name = "contact_" + std::to_string(i);
    contact.direction = hybrid::Crossing::kFalling;
    contact.function = [i, gap](double, hybrid::VecRef x) { return gap + x[2 * i + 2] - x[2 * i]; };
    contact.gradient = [i](double, hybrid::VecRef, hybrid::VecOut grad) {
      grad.setZero();
      grad[2 * i] = -1.0;
      grad[2 * i + 2] = 1.0;
    };
    contact.reset = [i, e](double, hybrid::VecRef x) {
      hybrid::Vector xp = x;
      const double va = x[2 * i + 1];
      const double vb = x[2 * i + 3];
      xp[2 * i + 1] = 0.5 * (1.0 - e) * va + 0.5 * (1.0 + e) * vb;
      xp[2 * i + 3] = 0.5 * (1.0 + e) * va + 0.5 * (1.0 - e) * vb;
      return xp;
    };
    mode.guards.push_back(std::move(contact));
  }
  return hybrid::HybridSystem({std::move(mode)});
}

hybrid::Vector impact_chain_initial_state(const ImpactChainParams& p) {
  p.validate();
  hybrid::Vector x = hybrid::Vector::Zero(2 * p.balls);
  for (int i = 0; i < p.balls; ++i) x[2 * i] = p.amplitude * std::sin(1.7 * i);
  x[1] = p.kick;
  return x;
}

double impact_chain_energy(const ImpactChainParams& p, hybrid::VecRef x) {
  double energy = 0.0;
  for (int i = 0; i < p.balls; ++i) {
    const double u = x[2 * i];
    energy += 0.5 * p.mass * x[2 * i + 1] * x[2 * i + 1] + 0.5 * p.k_anchor * u * u;
    if (i + 1 < p.balls) {
      const double d = x[2 * i + 2] - u;
      energy += 0.5 * p.k_coupling * d * d;
    }
  }
  return energy;
}

double impact_chain_impact_loss(const ImpactChainParams& p, hybrid::VecRef x, int i) {
  const double dv = x[2 * i + 1] - x[2 * i + 3];
  return 0.25 * p.mass * (1.0 - p.restitution * p.restitution) * dv * dv;
}

}  // namespace stride::models
