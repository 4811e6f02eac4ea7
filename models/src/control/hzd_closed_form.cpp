#include "stride/models/control/hzd_closed_form.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::models::control {
namespace {

// Gauss-Kronrod 7-15 nodes and weights on [−1, 1] (QUADPACK qk15). Odd-index nodes are the
// Gauss-Legendre 7-point nodes.
constexpr std::array<double, 8> kXgk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr std::array<double, 8> kWgk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr std::array<double, 4> kWg = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

struct PanelResult {
  double kronrod;
  double error;
};

PanelResult gauss_kronrod_15(const ScalarFunction& f, double a, double b) {
  const double center = 0.5 * (a + b);
  const double half = 0.5 * (b - a);
  const double fc = f(center);
  double kronrod = kWgk[7] * fc;
  double gauss = kWg[3] * fc;
  for (int j = 0; j < 7; ++j) {
    const double dx = half * kXgk[j];
    const double fsum = f(center - dx) + f(center + dx);
    kronrod += kWgk[j] * fsum;
    if (j % 2 == 1) gauss += kWg[j / 2] * fsum;
  }
  return {kronrod * half, std::abs((kronrod - gauss) * half)};
}

// Recursive bisection until the Kronrod-Gauss difference meets the tolerance.
double adaptive_panel(const ScalarFunction& f, double a, double b, double abs_tol, double rel_tol, int depth,
                      bool* converged, double* error_sum) {
  const PanelResult r = gauss_kronrod_15(f, a, b);
  const double target = std::max(abs_tol, rel_tol * std::abs(r.kronrod));
  if (r.error <= target || !std::isfinite(r.kronrod)) {
    *error_sum += r.error;
    return r.kronrod;
  }
  if (depth <= 0) {
    *converged = false;
    *error_sum += r.error;
    return r.kronrod;
  }
  const double mid = 0.5 * (a + b);
  return adaptive_panel(f, a, mid, 0.5 * abs_tol, rel_tol, depth - 1, converged, error_sum) +
         adaptive_panel(f, mid, b, 0.5 * abs_tol, rel_tol, depth - 1, converged, error_sum);
}

}  // namespace

void PotentialOptions::validate() const {
  if (n_theta < 2)
    throw std::invalid_argument("PotentialOptions: expected n_theta >= 2, got " + std::to_string(n_theta));
  if (!(absolute_tolerance >= 0) || !(relative_tolerance >= 0) ||
      (absolute_tolerance == 0 && relative_tolerance == 0)) {
    throw std::invalid_argument("PotentialOptions: tolerances must be non-negative and not both zero");
  }
  if (max_depth < 0)
    throw std::invalid_argument("PotentialOptions: expected max_depth >= 0, got " +
                                std::to_string(max_depth));
}

ZeroDynamicsPotential zero_dynamics_potential(const ScalarFunction& integrand, double theta_plus,
                                              double theta_minus, const PotentialOptions& options) {
  options.validate();
  if (!integrand) throw std::invalid_argument("zero_dynamics_potential: empty integrand");
  if (!std::isfinite(theta_plus) || !std::isfinite(theta_minus) || theta_plus == theta_minus) {
    throw std::invalid_argument(
        "zero_dynamics_potential: theta_plus and theta_minus must be finite and differ");
  }
  const int n = options.n_theta;
  ZeroDynamicsPotential out;
  out.theta = Eigen::VectorXd::LinSpaced(n, theta_plus, theta_minus);
  out.theta(n - 1) = theta_minus;  // exact end point
  out.v0 = Eigen::VectorXd::Zero(n);
  if (options.rule == QuadratureRule::kTrapezoidal) {
    // Composite trapezoidal rule of Bauer2016 Sec. 3.1 applied to eq. (56).
    double previous = integrand(out.theta(0));
    for (int i = 1; i < n; ++i) {
      const double current = integrand(out.theta(i));
      out.v0(i) = out.v0(i - 1) + 0.5 * (out.theta(i) - out.theta(i - 1)) * (previous + current);
      previous = current;
    }
    return out;
  }
  const double panel_abs_tol = options.absolute_tolerance / static_cast<double>(n - 1);
  for (int i = 1; i < n; ++i) {
    out.v0(i) = out.v0(i - 1) + adaptive_panel(integrand, out.theta(i - 1), out.theta(i), panel_abs_tol,
                                               options.relative_tolerance, options.max_depth, &out.converged,
                                               &out.error_estimate);
  }
  return out;
}

ZeroDynamicsPotential zero_dynamics_potential(const ScalarFunction& f_l1, const ScalarFunction& f_theta,
                                              double theta_plus, double theta_minus,
                                              const PotentialOptions& options) {
  if (!f_l1 || !f_theta) throw std::invalid_argument("zero_dynamics_potential: empty f_L1 or f_theta");
  return zero_dynamics_potential([&](double th) { return f_l1(th) / f_theta(th); }, theta_plus, theta_minus,
                                 options);
}

ZeroDynamicsPotential zero_dynamics_potential(const Eigen::Ref<const Eigen::VectorXd>& theta,
                                              const Eigen::Ref<const Eigen::VectorXd>& integrand) {
  if (theta.size() != integrand.size()) {
    throw std::invalid_argument("zero_dynamics_potential: expected " + std::to_string(theta.size()) +
                                " integrand samples, got " + std::to_string(integrand.size()));
  }
  if (theta.size() < 2) throw std::invalid_argument("zero_dynamics_potential: expected at least 2 samples");
  ZeroDynamicsPotential out;
  out.theta = theta;
  out.v0 = Eigen::VectorXd::Zero(theta.size());
  for (Eigen::Index i = 1; i < theta.size(); ++i) {
    out.v0(i) = out.v0(i - 1) + 0.5 * (theta(i) - theta(i - 1)) * (integrand(i - 1) + integrand(i));
  }
  return out;
}

std::optional<double> hzd_poincare_map(double l1_minus, double delta0,
                                       const ZeroDynamicsPotential& potential) {
  const double l1_plus = delta0 * l1_minus;                                         // Bauer2016 eq. (58)
  if (!(l1_plus * l1_plus + 2.0 * potential.minimum() > 0.0)) return std::nullopt;  // eq. (55) reaches 0
  return -std::sqrt(l1_plus * l1_plus + 2.0 * potential.end());                     // eq. (59)
}

std::optional<double> hzd_fixed_point(double delta0, double v0_minus) {
  const double radicand = 2.0 * v0_minus / (1.0 - delta0 * delta0);  // Bauer2016 eq. (60)
  if (!(radicand > 0.0) || !std::isfinite(radicand)) return std::nullopt;
  return -std::sqrt(radicand);
}

double hzd_l1_max(double delta0, double v0_min) {
  if (delta0 == 0.0 || !std::isfinite(delta0)) {
    throw std::invalid_argument("hzd_l1_max: expected a finite non-zero delta0");
  }
  if (v0_min > 0.0) {
    throw std::invalid_argument("hzd_l1_max: expected min V0 <= 0 (V0(theta+) = 0), got " +
                                std::to_string(v0_min));
  }
  return -std::sqrt(-2.0 * v0_min / (delta0 * delta0));  // Bauer2016 eq. (63)
}

double hzd_basin_relative_size(double l1_max, double l1_min, double l1_star) {
  if (l1_star == 0.0) throw std::invalid_argument("hzd_basin_relative_size: L1* must be non-zero");
  return (l1_max - l1_min) / std::abs(l1_star);  // Bauer2016 eq. (62), sign as in Sec. 5
}

HzdClosedForm analyze_hzd_closed_form(double delta0, const ZeroDynamicsPotential& potential) {
  HzdClosedForm out;
  out.delta0 = delta0;
  out.multiplier = hzd_multiplier(delta0);
  out.v0_minus = potential.end();
  out.v0_min = potential.minimum();
  out.l1_star = hzd_fixed_point(delta0, out.v0_minus);
  out.l1_max = hzd_l1_max(delta0, std::min(out.v0_min, 0.0));
  out.feasible = out.l1_star.has_value() && out.multiplier < 1.0 && *out.l1_star < out.l1_max;
  return out;
}

}  // namespace stride::models::control
