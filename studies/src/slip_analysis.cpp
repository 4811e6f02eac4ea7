#include "stride/studies/slip_analysis.hpp"

#include <cmath>
#include <stdexcept>

namespace stride::studies {
namespace {

namespace slip = models::slip;

/// Splits off the multiplier nearest +1 (the energy multiplier of a conservative system).
void split_energy_multiplier(const Eigen::VectorXcd& all, double& trivial, Eigen::VectorXcd& rest,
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

std::shared_ptr<const hybrid::HybridSystem> wrapped_vslip(const SlipParams& params,
                                                          std::shared_ptr<const ReferenceGait> reference) {
  slip::VslipOptions o;
  o.audit = false;
  o.wrap = true;
  return std::make_shared<const hybrid::HybridSystem>(slip::make_vslip(params, std::move(reference), o));
}

}  // namespace

analysis::PoincareOptions slip_poincare_options(const std::vector<std::string>& failure_guards,
                                                const hybrid::SimulatorOptions& simulator) {
  analysis::PoincareOptions o;
  o.simulator = simulator;
  o.simulator.record_dense_output = false;
  o.failure_guards = failure_guards;
  o.max_time = 10.0;
  return o;
}

std::unique_ptr<analysis::PoincareMap> make_passive_touchdown_map(const SlipParams& params,
                                                                  const hybrid::SimulatorOptions& simulator) {
  auto sys = std::make_shared<const hybrid::HybridSystem>(slip::make_passive_slip(params));
  return std::make_unique<analysis::PoincareMap>(
      sys, analysis::Section::event(slip::kSingleSupport, slip::kTouchdownGuard),
      slip_poincare_options(slip::passive_slip_failure_guards(), simulator));
}

PassiveGaitStability passive_gait_stability(const SlipParams& params, const PassiveGait& gait,
                                            const hybrid::SimulatorOptions& simulator) {
  PassiveGaitStability s;
  if (!gait.found) {
    s.message = "no gait";
    return s;
  }
  auto map = make_passive_touchdown_map(params, simulator);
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
  split_energy_multiplier(s.multipliers_fd, s.energy_multiplier_fd, s.nontrivial_fd, s.nontrivial_radius_fd);
  split_energy_multiplier(s.multipliers_variational, s.energy_multiplier_variational,
                          s.nontrivial_variational, s.nontrivial_radius_variational);
  s.ok = true;
  s.message = "ok";
  return s;
}

std::vector<GaitFamilyPoint> passive_gait_family(const SlipParams& params,
                                                 const std::vector<double>& energies,
                                                 const slip::GaitSearchOptions& search) {
  std::vector<GaitFamilyPoint> out;
  for (const double e : energies) {
    GaitFamilyPoint pt;
    pt.gait = slip::find_passive_gait(params, e, search);
    if (pt.gait.found) pt.stability = passive_gait_stability(params, pt.gait, search.simulator);
    out.push_back(std::move(pt));
  }
  return out;
}

std::unique_ptr<analysis::PoincareMap> make_vslip_touchdown_map(
    const SlipParams& params, std::shared_ptr<const ReferenceGait> reference,
    const hybrid::SimulatorOptions& simulator) {
  return std::make_unique<analysis::PoincareMap>(
      wrapped_vslip(params, std::move(reference)),
      analysis::Section::event(slip::kVslipSingle, slip::kTouchdownGuard),
      slip_poincare_options(slip::vslip_failure_guards(), simulator));
}

VslipOrbit vslip_periodic_orbit(const SlipParams& params, std::shared_ptr<const ReferenceGait> reference,
                                const hybrid::SimulatorOptions& simulator, double tolerance) {
  VslipOrbit r;
  auto map = make_vslip_touchdown_map(params, reference, simulator);
  analysis::OrbitOptions oo;
  oo.jacobian = analysis::JacobianMethod::kVariational;
  oo.both_methods = true;
  oo.tolerance = tolerance;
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

analysis::Section passive_midstance_section() {
  analysis::Section s = analysis::Section::hypersurface(
      slip::kSingleSupport, [](double, hybrid::VecRef x) { return x[0]; }, hybrid::Crossing::kRising);
  s.surface_gradient = [](double, hybrid::VecRef, hybrid::VecOut g) { g << 1.0, 0.0, 0.0, 0.0; };
  s.chart_drop = 0;
  return s;
}

analysis::Section vslip_midstance_section() {
  analysis::Section s = analysis::Section::hypersurface(
      slip::kVslipSingle, [](double, hybrid::VecRef x) { return x[0] - x[4]; }, hybrid::Crossing::kRising);
  s.surface_gradient = [](double, hybrid::VecRef, hybrid::VecOut g) { g << 1.0, 0.0, 0.0, 0.0, -1.0; };
  s.chart_drop = 0;
  return s;
}

analysis::BasinOptions SliceGrid::basin_options() const {
  analysis::BasinOptions bo;
  bo.axes = {0, 1};
  bo.lower = {height_lo, momentum_lo};
  bo.upper = {height_hi, momentum_hi};
  bo.resolution = {resolution, resolution};
  bo.max_steps = max_steps;
  bo.tolerance = tolerance;
  bo.threads = threads;
  return bo;
}

analysis::BasinResult passive_basin_slice(const SlipParams& params, const PassiveGait& gait,
                                          const SliceGrid& grid, const hybrid::SimulatorOptions& simulator) {
  auto sys = std::make_shared<const hybrid::HybridSystem>(slip::make_passive_slip(params));
  auto factory =
      analysis::make_map_factory(sys, passive_midstance_section(),
                                 slip_poincare_options(slip::passive_slip_failure_guards(), simulator));
  return analysis::basin_of_attraction(factory, gait.midstance_state, grid.basin_options());
}

analysis::PeriodicOrbit vslip_midstance_orbit(const SlipParams& params,
                                              std::shared_ptr<const ReferenceGait> reference,
                                              const hybrid::SimulatorOptions& simulator, double tolerance) {
  analysis::PoincareMap map(wrapped_vslip(params, reference), vslip_midstance_section(),
                            slip_poincare_options(slip::vslip_failure_guards(), simulator));
  analysis::OrbitOptions oo;
  oo.tolerance = tolerance;
  analysis::PeriodicOrbit orbit = analysis::find_periodic_orbit(map, reference->midstance_state(), oo);
  if (!orbit.converged) throw std::runtime_error("V-SLIP: no periodic orbit at mid-stance: " + orbit.reason);
  return orbit;
}

analysis::BasinResult vslip_basin_slice(const SlipParams& params,
                                        std::shared_ptr<const ReferenceGait> reference,
                                        const analysis::PeriodicOrbit& orbit, const SliceGrid& grid,
                                        const hybrid::SimulatorOptions& simulator) {
  auto factory =
      analysis::make_map_factory(wrapped_vslip(params, std::move(reference)), vslip_midstance_section(),
                                 slip_poincare_options(slip::vslip_failure_guards(), simulator));
  return analysis::basin_of_attraction(factory, orbit, grid.basin_options());
}

}  // namespace stride::studies
