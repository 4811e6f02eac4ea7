// Full-model verification of a Farrell gait (see farrell_verification.hpp).
#include "stride/studies/farrell_verification.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "stride/analysis/monodromy.hpp"
#include "stride/analysis/poincare.hpp"

namespace stride::studies {
namespace {

namespace rabbit = models::rabbit;
using rabbit::kPhaseIndex;
using rabbit::kPhaseRateIndex;
using rabbit::RabbitWalker;

[[noreturn]] void bad(const std::string& what, const std::string& expected, double got) {
  throw std::invalid_argument("FarrellVerificationOptions: " + what + ": expected " + expected + ", got " +
                              std::to_string(got));
}

analysis::PoincareOptions map_options(const FarrellVerificationOptions& o) {
  analysis::PoincareOptions po;
  po.simulator = o.solver;
  po.max_time = o.max_return_time;
  po.failure_guards = RabbitWalker::failure_guards();
  return po;
}

// Section-chart vectors (11, complex) lifted to the 12 states: the dropped coordinate keeps the
// linearized guard constant, ∇g·δx = 0.
Eigen::MatrixXcd lift(const Eigen::MatrixXcd& v, const Eigen::VectorXd& grad, int drop) {
  const int n = static_cast<int>(grad.size());
  Eigen::MatrixXcd out(n, v.cols());
  for (int c = 0; c < v.cols(); ++c) {
    std::complex<double> acc = 0.0;
    for (int i = 0, k = 0; i < n; ++i) {
      if (i == drop) continue;
      out(i, c) = v(k, c);
      acc += grad[i] * v(k, c);
      ++k;
    }
    out(drop, c) = -acc / grad[drop];
  }
  return out;
}

// ‖(δy, δẏ)‖/‖δx‖ at x (file comment of the header).
double transversality(const RabbitWalker& w, const Eigen::VectorXd& x, const Eigen::VectorXcd& dx) {
  const double s = x[kPhaseIndex], sd = x[kPhaseRateIndex];
  const Eigen::VectorXd d1 = w.reference().derivative(s), d2 = w.reference().second_derivative(s);
  Eigen::VectorXcd e(10);
  e.head(5) = dx.head(5) - d1.cast<std::complex<double>>() * dx[kPhaseIndex];
  e.tail(5) = dx.segment(5, 5) - (d2 * sd).cast<std::complex<double>>() * dx[kPhaseIndex] -
              d1.cast<std::complex<double>>() * dx[kPhaseRateIndex];
  return e.norm() / dx.norm();
}

FarrellMultipliers classify(const RabbitWalker& w, const Eigen::MatrixXd& chart, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& grad, int drop, double tolerance) {
  FarrellMultipliers m;
  Eigen::EigenSolver<Eigen::MatrixXd> es(chart);
  const Eigen::VectorXcd lambda = es.eigenvalues();
  const Eigen::MatrixXcd vectors = lift(es.eigenvectors(), grad, drop);
  const int n = static_cast<int>(lambda.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return std::abs(lambda[a]) > std::abs(lambda[b]); });
  m.all.resize(n);
  for (int i = 0; i < n; ++i) m.all[i] = lambda[order[i]];
  m.spectral_radius = n > 0 ? std::abs(m.all[0]) : 0.0;
  int zd = -1;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double t = transversality(w, x, vectors.col(i));
    if (t < best) {
      best = t;
      zd = i;
    }
  }
  m.zero_dynamics_transversality = best;
  if (zd >= 0 && best <= tolerance) m.zero_dynamics = lambda[zd];
  std::vector<int> rest;
  for (int i : order)
    if (!(m.zero_dynamics && i == zd)) rest.push_back(i);
  // rest is sorted by |λ| descending: the last two are the structural zeros.
  const int n_structural = std::min<int>(2, static_cast<int>(rest.size()));
  for (std::size_t k = 0; k < rest.size(); ++k) {
    if (static_cast<int>(k) >= static_cast<int>(rest.size()) - n_structural) {
      m.structural.push_back(lambda[rest[k]]);
    } else {
      m.transverse.push_back(lambda[rest[k]]);
    }
  }
  return m;
}

// Kernel of ∂R/∂x⁻ on the section's tangent space {∇g·δx = 0}.
void reset_kernel(const RabbitWalker& w, const Eigen::VectorXd& x, const Eigen::VectorXd& grad, int drop,
                  FarrellVerification& r) {
  Eigen::MatrixXd jr;
  (void)w.reset(x, &jr);
  const int n = static_cast<int>(x.size());
  Eigen::MatrixXd basis = lift(Eigen::MatrixXcd::Identity(n - 1, n - 1), grad, drop).real();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jr * basis, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  const double tol = 1e-10 * sv[0];
  int dim = 0;
  for (int i = 0; i < sv.size(); ++i) dim += sv[i] <= tol ? 1 : 0;
  r.reset_kernel_dimension = dim;
  bool phase = dim > 0;
  for (int k = 0; k < dim; ++k) {
    const Eigen::VectorXd v = basis * svd.matrixV().col(sv.size() - 1 - k);
    const double off = (v.head(10)).norm();
    phase = phase && off <= 1e-8 * v.norm();
  }
  r.reset_kernel_is_phase = phase;
}

void sample_orbit(const RabbitWalker& w, const FarrellVerificationOptions& o, FarrellVerification& r) {
  r.step = w.sample_step(r.post_impact, o.solver);
  const auto& s = r.step;
  r.step_time = s.step_time;
  r.step_length = s.step_length;
  r.speed = s.speed;
  r.min_normal_force = s.min_normal_force;
  r.max_friction_ratio = s.max_friction_ratio;
  r.fri_min = s.fri_min;
  r.fri_max = s.fri_max;
  r.min_clearance = s.min_clearance;
  r.cost_of_walking = s.cost_of_walking;
  r.violations = s.violations;
}

}  // namespace

hybrid::SimulatorOptions farrell_tight_solver() {
  hybrid::SimulatorOptions so;
  so.rtol = 1e-10;
  so.atol = 1e-12;
  return so;
}

void FarrellVerificationOptions::validate() const {
  solver.validate();
  if (!(sdot_guess > 0.0) || !std::isfinite(sdot_guess)) bad("sdot_guess", "> 0", sdot_guess);
  if (!(newton_tolerance > 0.0)) bad("newton_tolerance", "> 0", newton_tolerance);
  if (!(max_return_time > 0.0)) bad("max_return_time", "> 0", max_return_time);
  if (!(perturbation > 0.0)) bad("perturbation", "> 0", perturbation);
  if (!(convergence_threshold > 0.0)) bad("convergence_threshold", "> 0", convergence_threshold);
  if (!(zero_dynamics_tolerance > 0.0)) bad("zero_dynamics_tolerance", "> 0", zero_dynamics_tolerance);
}

FarrellVerification verify_farrell_gait(const RabbitWalker& walker, const FarrellVerificationOptions& o) {
  o.validate();
  FarrellVerification r;
  // The guess: one step from the zero-dynamics surface at s = 0, its pre-impact state.
  const rabbit::RabbitStep first = walker.sample_step(walker.state_on_reference(o.sdot_guess), o.solver);
  if (!first.completed) {
    r.reason = "the step from the guess did not reach the impact: " + first.status.message +
               (first.status.guard_name.empty() ? "" : " (guard " + first.status.guard_name + ")");
    return r;
  }
  analysis::PoincareMap map(walker.system(),
                            analysis::Section::event(rabbit::kRabbitStanceMode, rabbit::kRabbitImpactGuard),
                            map_options(o));
  analysis::OrbitOptions oo;
  oo.jacobian = analysis::JacobianMethod::kFiniteDifferences;  // valid for every law
  oo.tolerance = o.newton_tolerance;
  r.orbit = analysis::find_periodic_orbit(map, first.pre_impact, oo);
  if (!r.orbit.converged) {
    r.reason = "no fixed point: " + r.orbit.reason;
    return r;
  }
  r.converged = true;
  r.pre_impact = r.orbit.state;
  r.post_impact = walker.reset(r.pre_impact);
  r.zeta0 = walker.zeta(r.post_impact);
  r.sdot0 = r.post_impact[kPhaseRateIndex];
  const Eigen::VectorXd y = r.pre_impact.head(5) - walker.reference().position(r.pre_impact[kPhaseIndex]);
  r.max_output_error = y.cwiseAbs().maxCoeff();

  const Eigen::VectorXd grad = map.constraint_gradient(r.pre_impact);
  const int drop = map.chart_drop();
  r.fd = classify(walker, r.orbit.monodromy, r.pre_impact, grad, drop, o.zero_dynamics_tolerance);
  reset_kernel(walker, r.pre_impact, grad, drop, r);

  // Variational monodromy: only for a law differentiable on the orbit (on y = ẏ = 0).
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(5);
  if (!walker.controller().law().differentiable_at(zero, zero)) {
    r.variational_status = VariationalStatus::kNotApplicable;
    r.variational_reason = "the law '" + walker.controller().law().name() +
                           "' is not differentiable at y = ydot = 0, where the orbit lies (non-Lipschitz "
                           "finite-time law): the variational equations do not apply";
  } else {
    const analysis::MapJacobian mj = analysis::jacobian_variational(map, r.pre_impact);
    if (!mj.ok()) {
      r.variational_status = VariationalStatus::kFailed;
      r.variational_reason = mj.message;
    } else {
      r.variational_status = VariationalStatus::kComputed;
      r.variational = classify(walker, mj.chart, r.pre_impact, grad, drop, o.zero_dynamics_tolerance);
      double diff = 0.0;
      for (Eigen::Index i = 0; i < r.fd.all.size(); ++i)
        diff = std::max(diff, std::abs(r.fd.all[i] - r.variational->all[i]));
      r.max_multiplier_difference = diff;
      r.max_monodromy_difference = (r.orbit.monodromy - mj.chart).cwiseAbs().maxCoeff() /
                                   std::max(1.0, mj.chart.cwiseAbs().maxCoeff());
    }
  }

  sample_orbit(walker, o, r);
  Eigen::VectorXd perturbed = r.post_impact;
  for (int i = 0; i < 5; ++i) perturbed[i] += (i % 2 == 0 ? 1.0 : -1.0) * o.perturbation;
  r.convergence_time = walker.convergence_time(perturbed, o.convergence_threshold, o.solver);
  return r;
}

std::vector<ZetaReturn> zeta_returns(const RabbitWalker& walker, const std::vector<double>& zeta0,
                                     const hybrid::SimulatorOptions& solver, double max_step_time) {
  hybrid::SimulatorOptions so = solver;
  so.record_dense_output = false;
  hybrid::Simulator sim(walker.system(), so);
  hybrid::SimulationObserver stop;
  stop.on_event = [](const hybrid::EventRecord&) { return hybrid::ObserverAction::kStop; };
  std::vector<ZetaReturn> out;
  for (double z : zeta0) {
    if (!(z >= 0.0))
      throw std::invalid_argument("zeta_returns: zeta0: expected >= 0, got " + std::to_string(z));
    ZetaReturn zr;
    zr.zeta0 = z;
    const hybrid::SimulationResult res =
        sim.run(0, 0.0, walker.state_on_reference(walker.sdot_for_zeta(z)), max_step_time, stop);
    if (!res.trajectory.events.empty() &&
        res.trajectory.events.front().guard_name == rabbit::kRabbitImpactGuard) {
      zr.zeta1 = walker.zeta(res.trajectory.events.front().state_after);
    } else {
      zr.failure = res.status.guard_name.empty() ? std::string(hybrid::to_string(res.status.reason))
                                                 : res.status.guard_name;
    }
    out.push_back(zr);
  }
  return out;
}

}  // namespace stride::studies
