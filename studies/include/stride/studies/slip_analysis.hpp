#pragma once
/// \file slip_analysis.hpp
/// Stability analysis of the passive SLIP gaits and the closed-loop V-SLIP of Visser et al. with
/// Stride's analysis layer (Poincaré maps, monodromy by finite differences and by variational
/// equations with saltation matrices, Floquet multipliers, basins of attraction). Part of
/// Stride::studies, which links the models and the analysis libraries.
///
/// Every function that simulates takes the integrator settings it uses; the defaults are the
/// named settings below, and a study passes its scenario's [solver] settings instead.

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "stride/analysis/basin.hpp"
#include "stride/analysis/monodromy.hpp"
#include "stride/analysis/periodic_orbit.hpp"
#include "stride/analysis/poincare.hpp"
#include "stride/models/slip/passive_slip.hpp"
#include "stride/models/slip/reference_gait.hpp"
#include "stride/models/slip/vslip.hpp"

namespace stride::studies {

using models::slip::PassiveGait;
using models::slip::ReferenceGait;
using models::slip::SlipParams;

/// Poincaré-map settings for the SLIP models: `simulator` (without dense output), the model's
/// failure guards, 10 s per return at most.
analysis::PoincareOptions slip_poincare_options(const std::vector<std::string>& failure_guards,
                                                const hybrid::SimulatorOptions& simulator);

/// Monodromy of a passive gait on the touchdown section (guard "touchdown" of "single"; chart
/// (ξ, p1, p2), q2 = L0 sin α0 dropped), both ways. The passive SLIP conserves energy, so one
/// multiplier is exactly 1 (perturbations along the family, to another energy level);
/// `nontrivial` holds the other two and `nontrivial_radius` their largest modulus, which
/// decides stability on the energy level set (Geyer et al. 2006).
struct PassiveGaitStability {
  bool ok = false;
  std::string message;
  hybrid::Matrix monodromy_fd;                               ///< 3 × 3, central differences
  hybrid::Matrix monodromy_variational;                      ///< 3 × 3, variational equations with saltation
  Eigen::VectorXcd multipliers_fd, multipliers_variational;  ///< by |λ| descending
  Eigen::VectorXcd nontrivial_fd, nontrivial_variational;    ///< without the one nearest 1
  double energy_multiplier_fd = 0.0, energy_multiplier_variational = 0.0;  ///< the one nearest 1
  double nontrivial_radius_fd = 0.0, nontrivial_radius_variational = 0.0;
  double return_error = 0.0;  ///< ‖P(x*) − x*‖∞ on the touchdown section
};

/// The touchdown-section Poincaré map of the passive SLIP.
std::unique_ptr<analysis::PoincareMap> make_passive_touchdown_map(
    const SlipParams& params,
    const hybrid::SimulatorOptions& simulator = models::slip::GaitSearchOptions::default_simulator());

/// Floquet analysis of a found passive gait (see PassiveGaitStability).
PassiveGaitStability passive_gait_stability(
    const SlipParams& params, const PassiveGait& gait,
    const hybrid::SimulatorOptions& simulator = models::slip::GaitSearchOptions::default_simulator());

/// One point of the passive gait family.
struct GaitFamilyPoint {
  PassiveGait gait;
  PassiveGaitStability stability;
};

/// Sweeps the system energy: at each E the main-family symmetric gait (find_passive_gait), its
/// speed D/T, step length, step time and Floquet multipliers by both monodromy methods (with
/// the search's simulator settings).
std::vector<GaitFamilyPoint> passive_gait_family(const SlipParams& params,
                                                 const std::vector<double>& energies,
                                                 const models::slip::GaitSearchOptions& search = {});

/// The closed-loop V-SLIP (wrapped, not audited) and its touchdown-section map.
std::unique_ptr<analysis::PoincareMap> make_vslip_touchdown_map(
    const SlipParams& params, std::shared_ptr<const ReferenceGait> reference,
    const hybrid::SimulatorOptions& simulator = models::slip::vslip_simulator_options());

/// The closed-loop periodic orbit of the V-SLIP on the touchdown section (chart (q1, p1, p2, c1)),
/// found by Newton from the reference's touchdown state, with the monodromy by both methods.
struct VslipOrbit {
  analysis::PeriodicOrbit orbit;
  Eigen::VectorXcd multipliers_fd, multipliers_variational;  ///< by |λ| descending
  double radius_fd = 0.0, radius_variational = 0.0;          ///< max |λ|
  double step_time = 0.0;                                    ///< period of the orbit [s]
  double speed = 0.0;                                        ///< D / period [m/s]
};

/// See VslipOrbit; Newton to `tolerance` (chart infinity norm).
VslipOrbit vslip_periodic_orbit(
    const SlipParams& params, std::shared_ptr<const ReferenceGait> reference,
    const hybrid::SimulatorOptions& simulator = models::slip::vslip_simulator_options(),
    double tolerance = 1e-9);

/// Mid-stance section of the passive SLIP: ξ = 0 rising in "single"; chart (q2, p1, p2) (ξ
/// dropped), so chart axes 0 and 1 are the hip height and the horizontal momentum m_h q̇1.
analysis::Section passive_midstance_section();

/// Mid-stance section of the wrapped V-SLIP: q1 − c1 = 0 rising in "single"; chart
/// (q2, p1, p2, c1) (q1 dropped), so chart axes 0 and 1 are height and horizontal momentum.
analysis::Section vslip_midstance_section();

/// A 2-D basin slice over hip height × horizontal momentum (chart axes 0 and 1 of a mid-stance
/// section): a resolution² grid over height [height_lo, height_hi] and momentum
/// [momentum_lo, momentum_hi], at most `max_steps` returns, converged within `tolerance`.
struct SliceGrid {
  double height_lo = 0.0, height_hi = 0.0;
  double momentum_lo = 0.0, momentum_hi = 0.0;
  int resolution = 11;
  int max_steps = 20;
  double tolerance = 1e-6;
  int threads = 0;  ///< 0: all cores (analysis::BasinOptions::threads)
  [[nodiscard]] analysis::BasinOptions basin_options() const;
};

/// The slice of the passive gait on the mid-stance section. The passive SLIP conserves energy,
/// so a sample off the orbit's level cannot converge to it: "not converged" (survived max_steps
/// returns) versus "fell" is the meaningful split there.
analysis::BasinResult passive_basin_slice(const SlipParams& params, const PassiveGait& gait,
                                          const SliceGrid& grid, const hybrid::SimulatorOptions& simulator);

/// The periodic orbit of the closed-loop V-SLIP (wrapped) on its mid-stance section, found by
/// Newton from the reference's mid-stance state to `tolerance`. \throws std::runtime_error if
/// Newton does not converge.
analysis::PeriodicOrbit vslip_midstance_orbit(const SlipParams& params,
                                              std::shared_ptr<const ReferenceGait> reference,
                                              const hybrid::SimulatorOptions& simulator,
                                              double tolerance = 1e-8);

/// The slice of the closed-loop V-SLIP around `orbit` (vslip_midstance_orbit) on the mid-stance
/// section.
analysis::BasinResult vslip_basin_slice(const SlipParams& params,
                                        std::shared_ptr<const ReferenceGait> reference,
                                        const analysis::PeriodicOrbit& orbit, const SliceGrid& grid,
                                        const hybrid::SimulatorOptions& simulator);

}  // namespace stride::studies
