/// \file variational.cpp
/// Monodromy matrices of Poincaré maps: central finite differences and the variational
/// equations with saltation matrices (DESIGN.md, event failure mode 9).

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "differences.hpp"
#include "stride/analysis/monodromy.hpp"

namespace stride::analysis {

using hybrid::Matrix;
using hybrid::Vector;

namespace {

/// ∂x/∂z of the chart embedding at x: columns e_j for the kept coordinates, and in the
/// dropped row −(∂g/∂z_j)/(∂g/∂x_drop) so that perturbations stay on the section.
Matrix chart_embedding(const PoincareMap& map, const Vector& x) {
  const int n = map.dimension();
  const int drop = map.chart_drop();
  const Vector grad = map.constraint_gradient(x);
  Matrix e = Matrix::Zero(n, n - 1);
  for (int i = 0, j = 0; i < n; ++i) {
    if (i == drop) continue;
    e(i, j) = 1.0;
    e(drop, j) = -grad[i] / grad[drop];
    ++j;
  }
  return e;
}

/// Rows of the kept coordinates.
Matrix chart_rows(const PoincareMap& map, const Matrix& m) {
  const int n = map.dimension();
  const int drop = map.chart_drop();
  Matrix out(n - 1, m.cols());
  for (int i = 0, j = 0; i < n; ++i) {
    if (i != drop) out.row(j++) = m.row(i);
  }
  return out;
}

Matrix flow_jacobian(const hybrid::Mode& mode, double t, const Vector& x) {
  const int n = mode.dimension;
  Matrix a = Matrix::Zero(n, n);
  if (mode.flow.jacobian) {
    mode.flow.jacobian(t, x, a);
    return a;
  }
  return detail::central_jacobian(
      [&](const Vector& y) {
        Vector f(n);
        mode.flow.rhs(t, y, f);
        return f;
      },
      x, n);
}

Vector guard_gradient(const hybrid::Guard& guard, double t, const Vector& x) {
  Vector grad = Vector::Zero(x.size());
  if (guard.gradient) {
    guard.gradient(t, x, grad);
    return grad;
  }
  return detail::central_gradient([&](const Vector& y) { return guard.function(t, y); }, x);
}

double guard_time_derivative(const hybrid::Guard& guard, double t, const Vector& x) {
  if (guard.time_derivative) return guard.time_derivative(t, x);
  if (guard.gradient) return 0.0;  // documented: a given gradient without ∂g/∂t means ∂g/∂t = 0
  const double h = 1e-6 * std::max(1.0, std::abs(t));
  return (guard.function(t + h, x) - guard.function(t - h, x)) / (2.0 * h);
}

Matrix reset_jacobian(const hybrid::Guard& guard, int n_target, double t, const Vector& x) {
  const auto n = static_cast<int>(x.size());
  if (!guard.reset) return Matrix::Identity(n_target, n);
  Matrix j = Matrix::Zero(n_target, n);
  if (guard.reset_jacobian) {
    guard.reset_jacobian(t, x, j);
    return j;
  }
  return detail::central_jacobian([&](const Vector& y) { return Vector(guard.reset(t, y)); }, x, n_target);
}

/// S = ∂R/∂x + (f⁺ − ∂R/∂x f⁻) ∇gᵀ / (∇g·f⁻ + ∂g/∂t).
Matrix saltation(const hybrid::HybridSystem& sys, int mode, int guard_index, double t, const Vector& x_minus,
                 bool project_only) {
  const hybrid::Mode& m = sys.mode(mode);
  const hybrid::Guard& guard = m.guards[static_cast<size_t>(guard_index)];
  const int target = sys.target_of(mode, guard_index);
  const hybrid::Mode& mt = sys.mode(target);
  Vector f_minus(m.dimension);
  m.flow.rhs(t, x_minus, f_minus);
  const Vector grad = guard_gradient(guard, t, x_minus);
  const double rate = grad.dot(f_minus) + guard_time_derivative(guard, t, x_minus);
  if (rate == 0.0 || !std::isfinite(rate)) {
    throw std::runtime_error("saltation matrix: guard '" + guard.name + "' is crossed tangentially (ġ = 0)");
  }
  if (project_only) {
    return Matrix::Identity(m.dimension, m.dimension) - f_minus * grad.transpose() / rate;
  }
  const Matrix dr = reset_jacobian(guard, mt.dimension, t, x_minus);
  const Vector x_plus = guard.reset ? guard.reset(t, x_minus) : x_minus;
  Vector f_plus(mt.dimension);
  mt.flow.rhs(t, x_plus, f_plus);
  return dr + (f_plus - dr * f_minus) * grad.transpose() / rate;
}

/// The system augmented with Φ (n_mode × n_columns, column-major after the state) in every
/// mode; resets jump Φ by the saltation matrix, the section guard by the projection.
std::shared_ptr<const hybrid::HybridSystem> make_variational_system(
    std::shared_ptr<const hybrid::HybridSystem> base, int section_mode, int section_guard, int columns) {
  std::vector<hybrid::Mode> modes;
  for (int mi = 0; mi < base->num_modes(); ++mi) {
    const hybrid::Mode& m = base->mode(mi);
    const int n = m.dimension;
    hybrid::Mode a;
    a.name = m.name;
    a.dimension = n + n * columns;
    a.flow.rhs = [base, mi, n, columns](double t, hybrid::VecRef y, hybrid::VecOut dy) {
      const hybrid::Mode& mode = base->mode(mi);
      const Vector x = y.head(n);
      mode.flow.rhs(t, x, dy.head(n));
      const Matrix jac = flow_jacobian(mode, t, x);
      Eigen::Map<const Matrix> phi(y.data() + n, n, columns);
      Eigen::Map<Matrix>(dy.data() + n, n, columns) = jac * phi;
    };
    // Newton (BDF) Jacobian of the augmented flow: block diagonal with ∂f/∂x for the state and
    // for every column of Φ. The omitted coupling ∂(AΦ)/∂x only slows Newton's convergence a
    // little; it spares CVODE n(n+1) difference quotients of an n(n+1)-dimensional system.
    a.flow.jacobian = [base, mi, n, columns](double t, hybrid::VecRef y, hybrid::MatOut jac) {
      const Matrix a_block = flow_jacobian(base->mode(mi), t, y.head(n));
      for (int b = 0; b <= columns; ++b) jac.block(b * n, b * n, n, n) = a_block;
    };
    for (int gi = 0; gi < static_cast<int>(m.guards.size()); ++gi) {
      const hybrid::Guard& g = m.guards[static_cast<size_t>(gi)];
      hybrid::Guard ag;
      ag.name = g.name;
      ag.direction = g.direction;
      ag.target_mode = g.target_mode;
      ag.priority = g.priority;
      ag.terminal = g.terminal;
      ag.function = [base, mi, gi, n](double t, hybrid::VecRef y) {
        return base->mode(mi).guards[static_cast<size_t>(gi)].function(t, y.head(n));
      };
      const bool is_section = mi == section_mode && gi == section_guard;
      const int target = base->target_of(mi, gi);
      const bool pass_through = !g.reset && target == mi && !g.terminal;
      if (!pass_through) {
        const int nt = base->mode(target).dimension;
        ag.reset = [base, mi, gi, n, nt, columns, is_section](double t, hybrid::VecRef y) {
          const hybrid::Guard& guard = base->mode(mi).guards[static_cast<size_t>(gi)];
          const Vector x = y.head(n);
          Eigen::Map<const Matrix> phi(y.data() + n, n, columns);
          const Matrix s = saltation(*base, mi, gi, t, x, is_section);
          const int n_out = is_section ? n : nt;
          Vector out(n_out + n_out * columns);
          out.head(n_out) = is_section ? x : (guard.reset ? guard.reset(t, x) : x);
          Eigen::Map<Matrix>(out.data() + n_out, n_out, columns) = s * phi;
          return out;
        };
        if (is_section) ag.target_mode = m.name;  // the projection stays in the section's mode
      }
      a.guards.push_back(std::move(ag));
    }
    modes.push_back(std::move(a));
  }
  return std::make_shared<const hybrid::HybridSystem>(std::move(modes));
}

}  // namespace

MapJacobian jacobian_finite_differences(PoincareMap& map, const Vector& x, double step) {
  MapJacobian out;
  const int nc = map.chart_dimension();
  const PoincareReturn center = map.evaluate(x);
  out.map_evaluations = 1;
  if (!center.ok()) {
    out.failure = center.failure;
    out.message = center.message;
    return out;
  }
  out.image = center.state;
  out.return_time = center.return_time;
  const Vector z = map.to_chart(x);
  out.chart.resize(nc, nc);
  const double base_step = step > 0.0 ? step : std::cbrt(map.options().simulator.rtol);
  for (int j = 0; j < nc; ++j) {
    const double h = step > 0.0 ? step : base_step * std::max(1.0, std::abs(z[j]));
    Vector zp = z;
    Vector zm = z;
    zp[j] += h;
    zm[j] -= h;
    const PoincareReturn rp = map.evaluate(map.from_chart(zp));
    const PoincareReturn rm = map.evaluate(map.from_chart(zm));
    out.map_evaluations += 2;
    if (!rp.ok() || !rm.ok()) {
      out.failure = rp.ok() ? rm.failure : rp.failure;
      out.message =
          "finite-difference perturbation " + std::to_string(j) + ": " + (rp.ok() ? rm.message : rp.message);
      return out;
    }
    out.chart.col(j) = (map.to_chart(rp.state) - map.to_chart(rm.state)) / (2.0 * h);
  }
  return out;
}

MapJacobian jacobian_variational(PoincareMap& map, const Vector& x) {
  MapJacobian out;
  const int n = map.dimension();
  const auto& sys = map.system();
  const int sm = map.section_mode();
  const int sg = map.section_guard();
  const auto aug = make_variational_system(sys, sm, sg, n);
  hybrid::SimulatorOptions sopt = map.options().simulator;
  sopt.record_dense_output = false;
  // The augmented Newton Jacobian is block diagonal with blocks of the mode's size: a banded
  // solver of half-bandwidth n_max − 1 holds it exactly and costs O(n⁴) per factorization
  // instead of the dense O(n⁶) (measured, bench_monodromy: n = 10 from 20 to 7.7 map
  // evaluations' worth, n = 20 from 148 to 26).
  if (sopt.backend == hybrid::Backend::kCvode && sopt.cvode_method == hybrid::CvodeMethod::kBdf &&
      sopt.linear_solver == hybrid::LinearSolver::kDense) {
    int n_max = 1;
    for (int mi = 0; mi < sys->num_modes(); ++mi) n_max = std::max(n_max, sys->mode(mi).dimension);
    sopt.linear_solver = hybrid::LinearSolver::kBanded;
    sopt.band_upper = sopt.band_lower = n_max - 1;
  }
  hybrid::Simulator sim(aug, sopt);

  // Φ starts as the Jacobian of the section's own transition (event sections), else I.
  double t = 0.0;
  Vector current = x;
  Matrix phi_total = Matrix::Identity(n, n);
  for (int c = 0; c < map.options().crossings; ++c) {
    int m = sm;
    Vector start = current;
    Matrix phi0 = Matrix::Identity(n, n);
    const hybrid::Guard& sguard = sys->mode(sm).guards[static_cast<size_t>(sg)];
    if (map.is_event_section()) {
      m = sys->target_of(sm, sg);
      const int nt = sys->mode(m).dimension;
      phi0 = saltation(*sys, sm, sg, t, current, false);
      start = sguard.reset ? sguard.reset(t, current) : current;
      if (phi0.rows() != nt) throw std::logic_error("saltation: dimension mismatch");
    }
    const int nm = sys->mode(m).dimension;
    Vector y(nm + nm * n);
    y.head(nm) = start;
    Eigen::Map<Matrix>(y.data() + nm, nm, n) = phi0;
    const hybrid::SimulationResult r = sim.run(m, t, y, t + map.options().max_time);
    ++out.map_evaluations;
    const bool returned = r.status.reason == hybrid::StopReason::kTerminalEvent &&
                          !r.trajectory.events.empty() && r.trajectory.events.back().mode_before == sm &&
                          r.trajectory.events.back().guard == sg;
    if (!returned) {
      out.failure = r.status.reason == hybrid::StopReason::kZeno            ? ReturnFailure::kZeno
                    : r.status.reason == hybrid::StopReason::kNonFinite     ? ReturnFailure::kNonFinite
                    : r.status.reason == hybrid::StopReason::kSolverFailure ? ReturnFailure::kSolverFailure
                    : r.status.reason == hybrid::StopReason::kTerminalEvent ? ReturnFailure::kFell
                                                                            : ReturnFailure::kNoReturn;
      out.message = "variational run: " + r.status.message;
      return out;
    }
    const hybrid::EventRecord& e = r.trajectory.events.back();
    current = e.state_after.head(n);
    phi_total = Eigen::Map<const Matrix>(e.state_after.data() + n, n, n) * phi_total;
    t = e.time;
  }
  out.image = current;
  out.return_time = t;
  out.full = phi_total;
  out.chart = chart_rows(map, phi_total * chart_embedding(map, x));
  return out;
}

FloquetAnalysis floquet_analysis(const Matrix& chart, const Matrix& full) {
  FloquetAnalysis out;
  auto sorted = [](const Eigen::VectorXcd& v) {
    std::vector<std::complex<double>> e(v.data(), v.data() + v.size());
    std::stable_sort(e.begin(), e.end(), [](auto a, auto b) { return std::abs(a) > std::abs(b); });
    return Eigen::VectorXcd(Eigen::Map<Eigen::VectorXcd>(e.data(), static_cast<Eigen::Index>(e.size())));
  };
  if (chart.size() > 0) out.multipliers = sorted(Eigen::EigenSolver<Matrix>(chart).eigenvalues());
  if (full.size() > 0) {
    out.full_multipliers = sorted(Eigen::EigenSolver<Matrix>(full).eigenvalues());
    // The trivial multiplier is the full one farthest from every chart multiplier.
    double worst = -1.0;
    for (Eigen::Index i = 0; i < out.full_multipliers.size(); ++i) {
      double nearest = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < out.multipliers.size(); ++j) {
        nearest = std::min(nearest, std::abs(out.full_multipliers[i] - out.multipliers[j]));
      }
      if (nearest > worst) {
        worst = nearest;
        out.trivial_index = static_cast<int>(i);
      }
    }
  }
  for (Eigen::Index j = 0; j < out.multipliers.size(); ++j) {
    out.spectral_radius = std::max(out.spectral_radius, std::abs(out.multipliers[j]));
  }
  out.stable = out.spectral_radius < 1.0;
  out.digits_per_step = out.spectral_radius > 0.0 ? -std::log10(out.spectral_radius) : 16.0;
  return out;
}

}  // namespace stride::analysis
