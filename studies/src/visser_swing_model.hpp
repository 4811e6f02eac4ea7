#pragma once
// What the swing-leg section needs of a model, so that the V-SLIP with feet and with knees share
// one code path (not installed).
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "stride/analysis/poincare.hpp"
#include "stride/studies/visser_study.hpp"

namespace stride::studies {

struct SwingModel {
  std::string key;    // "feet" or "knees": the claim ids
  std::string title;  // for the section heading
  std::string proposition;
  std::shared_ptr<const hybrid::HybridSystem> audited, plain;
  hybrid::Vector reference_start;  // single-support state just after a lift-off of the reference (no audit)
  int single_dim = 0;
  double total_mass = 0.0, gravity = 0.0, stiffness = 0.0, hip_mass = 0.0, foot_mass = 0.0;
  models::slip::HipReference reference;
  std::function<models::slip::WalkResult(const hybrid::Vector& x0, int steps,
                                         const hybrid::SimulatorOptions&)>
      walk;
  std::function<hybrid::Vector(std::string_view mode, const hybrid::Vector& x)> errors;
  std::function<Eigen::Vector2d(std::string_view mode, const hybrid::Vector& x)>
      stiffness_of;  // k1, k2 (NaN)
  std::function<double(std::string_view mode, const hybrid::Vector& x)> energy;
  std::function<hybrid::Vector(const hybrid::Vector& double_support)>
      lift_off;  // the lift-off map (no audit)
  // Walk over a single step of height dz from reference_start: steps, tolerance, settings.
  std::function<models::slip::SwingStepResponse(double dz, int steps, double tolerance,
                                                const hybrid::SimulatorOptions&)>
      step_response;
};

/// The model of `kind` with `params` (for kFeet only params.base) on `reference`.
SwingModel make_swing_model(SwingKind kind, const models::slip::VslipKneesParams& params,
                            const models::slip::HipReference& reference);

/// Poincaré settings on the lift-off section: `simulator` without dense output, the failure
/// guards fall, flight, front_lift_off, 5 s per return.
analysis::PoincareOptions swing_map_options(const hybrid::SimulatorOptions& simulator);

/// The lift-off section (guard "lift_off" of "double_support_band"), chart without q1, so chart
/// axes 0 and 1 are the hip height q2 and the momentum p1 = m_h q̇1 at lift-off.
analysis::Section swing_section();

/// The closed-loop orbit on the lift-off section by Newton (both monodromy methods) from the
/// state before the 6th lift-off of a walk from the reference's start, to `tolerance`.
/// Not converged (with the reason) when the walk does not reach 6 lift-offs.
analysis::PeriodicOrbit swing_orbit(const SwingModel& m, const hybrid::SimulatorOptions& simulator,
                                    double tolerance = 1e-9);

}  // namespace stride::studies
