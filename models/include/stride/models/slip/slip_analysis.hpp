#pragma once
/// \file slip_analysis.hpp
/// Stability analysis of the passive SLIP gaits and the closed-loop V-SLIP with Stride's
/// analysis layer (Poincaré maps, monodromy by finite differences and by variational equations
/// with saltation matrices, Floquet multipliers, basins of attraction).
///
/// Header-only on purpose: the stride_models library does not link stride_analysis, so these
/// thin wrappers are compiled in the program that uses them (which links Stride::analysis).

#include <cmath>
#include <complex>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "stride/analysis/basin.hpp"
#include "stride/analysis/monodromy.hpp"
#include "stride/analysis/periodic_orbit.hpp"
#include "stride/analysis/poincare.hpp"
#include "stride/models/slip/passive_slip.hpp"
#include "stride/models/slip/reference_gait.hpp"
#include "stride/models/slip/vslip.hpp"

namespace stride::models::slip {

/// Poincaré-map settings for the SLIP models: CVODE BDF at rtol 1e-11 / atol 1e-12, the
/// model's failure guards, 10 s per return at most.
inline analysis::PoincareOptions slip_poincare_options(const std::vector<std::string>& failure_guards) {
  analysis::PoincareOptions o;
  o.simulator.backend = hybrid::Backend::kCvode;
  o.simulator.rtol = 1e-11;
  o.simulator.atol = 1e-12;
  o.simulator.record_dense_output = false;
  o.failure_guards = failure_guards;
  o.max_time = 10.0;
  return o;
}

/// Monodromy of a passive gait on the touchdown section (guard "touchdown" of "single"; chart
/// (ξ, p1, p2), q2 = L0 sin α0 dropped), both ways. The passive SLIP conserves energy, so one
/// multiplier is exactly 1 (perturbations along the family, to another energy level);
/// `nontrivial` holds the other two and `nontrivial_radius` their largest modulus, which
/// decides stability on the energy level set (Geyer et al. 2006).
struct PassiveGaitStability {
  bool ok = false;
  std::string message;
  Matrix monodromy_fd;                                       ///< 3 × 3, central differences
  Matrix monodromy_variational;                              ///< 3 × 3, variational equations with saltation
  Eigen::VectorXcd multipliers_fd, multipliers_variational;  ///< by |λ| descending
  Eigen::VectorXcd nontrivial_fd, nontrivial_variational;    ///< without the one nearest 1
  double energy_multiplier_fd = 0.0, energy_multiplier_variational = 0.0;  ///< the one nearest 1
  double nontrivial_radius_fd = 0.0, nontrivial_radius_variational = 0.0;
  double return_error = 0.0;  ///< ‖P(x*) − x*‖∞ on the touchdown section
};

namespace detail {
/// Splits off the multiplier nearest +1.
inline void split_energy_multiplier(const Eigen::VectorXcd& all, double& trivial, Eigen::VectorXcd& rest,
                                    double& radius) {
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < all.size(); ++i) {
    if (std::abs(all[i] - 1.0) < std::abs(all[best] - 1.0)) best = i;
  }
  trivial = all.size() > 0 ? all[best].real() : 0.0;
  rest.resize(all.size() > 0 ? all.size() - 1 : 0);
  radius = 0.0;
  for (Eigen::Index i = 0, j = 0; i < all.size(); ++i) {
    if (i == best) continue;
    rest[j++] = all[i];
    radius = std::max(radius, std::abs(all[i]));
  }
}
}  // namespace detail

/// The touchdown-section Poincaré map of the passive SLIP.
inline std::unique_ptr<analysis::PoincareMap> make_passive_touchdown_map(const SlipParams& params) {
  auto sys = std::make_shared<const hybrid::HybridSystem>(make_passive_slip(params));
  return std::make_unique<analysis::PoincareMap>(sys, analysis::Section::event(kSingleSupport, "touchdown"),
                                                 slip_poincare_options(passive_slip_failure_guards()));
}

/// Floquet analysis of a found passive gait (see PassiveGaitStability).
inline PassiveGaitStability passive_gait_stability(const SlipParams& params, const PassiveGait& gait) {
  PassiveGaitStability s;
  if (!gait.found) {
    s.message = "no gait";
    return s;
  }
  auto map = make_passive_touchdown_map(params);
  map->set_reference(gait.touchdown_state);
  const analysis::PoincareReturn ret = map->evaluate(gait.touchdown_state);
  if (!ret.ok()) {
    s.message = "the gait does not return: " + ret.message;
    return s;
  }
  s.return_error = (ret.state - gait.touchdown_state).cwiseAbs().maxCoeff();
  const analysis::MapJacobian fd = analysis::jacobian_finite_differences(*map, gait.touchdown_state);
  const analysis::MapJacobian var = analysis::jacobian_variational(*map, gait.touchdown_state);
  if (!fd.ok() || !var.ok()) {
    s.message = "monodromy failed: " + fd.message + " " + var.message;
    return s;
  }
  s.monodromy_fd = fd.chart;
  s.monodromy_variational = var.chart;
  s.multipliers_fd = analysis::floquet_analysis(fd.chart).multipliers;
  s.multipliers_variational = analysis::floquet_analysis(var.chart).multipliers;
  detail::split_energy_multiplier(s.multipliers_fd, s.energy_multiplier_fd, s.nontrivial_fd,
                                  s.nontrivial_radius_fd);
  detail::split_energy_multiplier(s.multipliers_variational, s.energy_multiplier_variational,
                                  s.nontrivial_variational, s.nontrivial_radius_variational);
  s.ok = true;
  s.message = "ok";
  return s;
}

/// One point of the passive gait family.
struct GaitFamilyPoint {
  PassiveGait gait;
  PassiveGaitStability stability;
};

/// Sweeps the system energy: at each E the main-family symmetric gait (find_passive_gait), its
/// speed D/T, step length, step time and Floquet multipliers by both monodromy methods.
inline std::vector<GaitFamilyPoint> passive_gait_family(const SlipParams& params,
                                                        const std::vector<double>& energies,
                                                        const GaitSearchOptions& search = {}) {
  std::vector<GaitFamilyPoint> out;
  for (const double e : energies) {
    GaitFamilyPoint pt;
    pt.gait = find_passive_gait(params, e, search);
    if (pt.gait.found) pt.stability = passive_gait_stability(params, pt.gait);
    out.push_back(std::move(pt));
  }
  return out;
}

/// The closed-loop V-SLIP (wrapped, not audited) and its touchdown-section map.
inline std::unique_ptr<analysis::PoincareMap> make_vslip_touchdown_map(
    const SlipParams& params, std::shared_ptr<const ReferenceGait> reference) {
  VslipOptions o;
  o.audit = false;
  o.wrap = true;
  auto sys = std::make_shared<const hybrid::HybridSystem>(make_vslip(params, reference, o));
  auto po = slip_poincare_options(vslip_failure_guards());
  po.simulator.rtol = 1e-10;
  po.simulator.atol = 1e-11;
  return std::make_unique<analysis::PoincareMap>(sys, analysis::Section::event("single", "touchdown"), po);
}

/// The closed-loop periodic orbit of the V-SLIP on the touchdown section (chart (q1, p1, p2, c1)),
/// found by Newton from the reference's touchdown state, with the monodromy by both methods.
struct VslipOrbit {
  analysis::PeriodicOrbit orbit;
  Eigen::VectorXcd multipliers_fd, multipliers_variational;  ///< by |λ| descending
  double radius_fd = 0.0, radius_variational = 0.0;          ///< max |λ|
  double step_time = 0.0;                                    ///< period of the orbit [s]
  double speed = 0.0;                                        ///< D / period [m/s]
};

inline VslipOrbit vslip_periodic_orbit(const SlipParams& params,
                                       std::shared_ptr<const ReferenceGait> reference) {
  VslipOrbit r;
  auto map = make_vslip_touchdown_map(params, reference);
  analysis::OrbitOptions oo;
  oo.jacobian = analysis::JacobianMethod::kVariational;
  oo.both_methods = true;
  oo.tolerance = 1e-9;
  r.orbit = analysis::find_periodic_orbit(*map, reference->touchdown_state(), oo);
  if (!r.orbit.converged) return r;
  r.multipliers_variational = analysis::floquet_analysis(r.orbit.monodromy).multipliers;
  r.radius_variational = r.multipliers_variational.cwiseAbs().maxCoeff();
  if (r.orbit.monodromy_other.size() > 0) {
    r.multipliers_fd = analysis::floquet_analysis(r.orbit.monodromy_other).multipliers;
    r.radius_fd = r.multipliers_fd.cwiseAbs().maxCoeff();
  }
  r.step_time = r.orbit.period;
  r.speed = reference->step_length() / r.orbit.period;
  return r;
}

/// Mid-stance section of the passive SLIP: ξ = 0 rising in "single"; chart (q2, p1, p2) (ξ
/// dropped), so chart axes 0 and 1 are the hip height and the horizontal momentum m_h q̇1.
inline analysis::Section passive_midstance_section() {
  analysis::Section s = analysis::Section::hypersurface(
      kSingleSupport, [](double, hybrid::VecRef x) { return x[0]; }, hybrid::Crossing::kRising);
  s.surface_gradient = [](double, hybrid::VecRef, hybrid::VecOut g) { g << 1.0, 0.0, 0.0, 0.0; };
  s.chart_drop = 0;
  return s;
}

/// Mid-stance section of the wrapped V-SLIP: q1 − c1 = 0 rising in "single"; chart
/// (q2, p1, p2, c1) (q1 dropped), so chart axes 0 and 1 are height and horizontal momentum.
inline analysis::Section vslip_midstance_section() {
  analysis::Section s = analysis::Section::hypersurface(
      "single", [](double, hybrid::VecRef x) { return x[0] - x[4]; }, hybrid::Crossing::kRising);
  s.surface_gradient = [](double, hybrid::VecRef, hybrid::VecOut g) { g << 1.0, 0.0, 0.0, 0.0, -1.0; };
  s.chart_drop = 0;
  return s;
}

/// A 2-D basin slice (hip height × horizontal momentum at mid-stance) of the passive gait on the
/// mid-stance section: a `resolution`² grid over height [lo, hi] and p1 ∈ [f_lo, f_hi]·p1*, at
/// most `max_steps` returns. The passive SLIP conserves energy, so a sample off the orbit's level
/// cannot converge to it: "not converged" (survived max_steps returns) versus "fell" is the
/// meaningful split there.
inline analysis::BasinResult passive_basin_slice(const SlipParams& params, const PassiveGait& gait,
                                                 double height_lo, double height_hi,
                                                 double momentum_factor_lo, double momentum_factor_hi,
                                                 int resolution = 15, int max_steps = 20) {
  auto sys = std::make_shared<const hybrid::HybridSystem>(make_passive_slip(params));
  auto po = slip_poincare_options(passive_slip_failure_guards());
  po.simulator.rtol = 1e-9;
  po.simulator.atol = 1e-10;
  auto factory = analysis::make_map_factory(sys, passive_midstance_section(), po);
  analysis::BasinOptions bo;
  bo.axes = {0, 1};
  const double p1 = gait.midstance_state[2];
  bo.lower = {height_lo, momentum_factor_lo * p1};
  bo.upper = {height_hi, momentum_factor_hi * p1};
  bo.resolution = {resolution, resolution};
  bo.max_steps = max_steps;
  bo.tolerance = 1e-6;
  return analysis::basin_of_attraction(factory, gait.midstance_state, bo);
}

/// The same slice for the closed-loop V-SLIP (wrapped) on its mid-stance section, around its
/// periodic orbit there (found by Newton from the reference's mid-stance state). Converged: within
/// `tolerance` of the orbit in chart coordinates after at most `max_steps` returns.
inline analysis::BasinResult vslip_basin_slice(const SlipParams& params,
                                               std::shared_ptr<const ReferenceGait> reference,
                                               double height_lo, double height_hi, double momentum_factor_lo,
                                               double momentum_factor_hi, int resolution = 15,
                                               int max_steps = 30, double tolerance = 1e-5) {
  VslipOptions o;
  o.audit = false;
  o.wrap = true;
  auto sys = std::make_shared<const hybrid::HybridSystem>(make_vslip(params, reference, o));
  auto po = slip_poincare_options(vslip_failure_guards());
  po.simulator.rtol = 1e-8;
  po.simulator.atol = 1e-9;
  const analysis::Section section = vslip_midstance_section();
  analysis::PoincareMap map(sys, section, po);
  const Vector& ms = reference->midstance_state();
  analysis::OrbitOptions oo;
  oo.tolerance = 1e-8;
  const analysis::PeriodicOrbit orbit = analysis::find_periodic_orbit(map, ms, oo);
  if (!orbit.converged) throw std::runtime_error("vslip_basin_slice: no orbit: " + orbit.reason);
  auto factory = analysis::make_map_factory(sys, section, po);
  analysis::BasinOptions bo;
  bo.axes = {0, 1};
  const double p1 = orbit.state[2];
  bo.lower = {height_lo, momentum_factor_lo * p1};
  bo.upper = {height_hi, momentum_factor_hi * p1};
  bo.resolution = {resolution, resolution};
  bo.max_steps = max_steps;
  bo.tolerance = tolerance;
  return analysis::basin_of_attraction(factory, orbit, bo);
}

}  // namespace stride::models::slip
