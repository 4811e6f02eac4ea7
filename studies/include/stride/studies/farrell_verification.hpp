#pragma once
/// \file farrell_verification.hpp
/// Full-model verification of a Farrell gait (Stride issue 15): the reference motion q^d(s) under
/// the time-scaling law (rabbit_walker.hpp) simulated on the 12-state closed loop, against the
/// closed form of Farrell Sec. IV (ζ*(0) of eq. (26), the multiplier δ² of eq. (28), the ζ map
/// φ of eq. (25)).
///
/// Section. The Poincaré map is evaluated on the impact guard (pre-impact states x⁻, the event
/// section of analysis/poincare.hpp); the post-impact fixed point x⁺ = Δ(x⁻) (s = 0) is reported
/// as well. A section at s = 0 itself would sit exactly where every reset lands (the simulator
/// re-arms such a guard instead of firing it). The maps on the two sections are R∘F and F∘R, so
/// their nonzero multipliers coincide.
///
/// Multipliers (11 in the section chart). Both the finite-difference monodromy and, where it
/// applies, the variational one (saltation matrices; analysis/monodromy.hpp) are classified:
///   - zero dynamics: the eigenvalue whose eigenvector (lifted to the 12 states) has the smallest
///     transverse part ‖(δy, δẏ)‖/‖δx‖ with δy = δq − q^d'(s) δs, δẏ = δq̇ − q^d''(s) ṡ δs −
///     q^d'(s) δṡ (the tangent of the surface y = ẏ = 0); it must be δ² (eq. (28));
///   - structural zeros (2): the reset forgets s⁻ and ṡ⁻ (s⁺ = 0 and ṡ⁺ = σ_A⁺/(d5(q⁺) q^d'(0))
///     are functions of (q⁺, q̇⁺)), so ∂R/∂x⁻ restricted to the section has a 2-dimensional kernel,
///     spanned by the s⁻ and ṡ⁻ directions (checked: `reset_kernel_*`); they are taken as the two
///     smallest |λ| after the zero-dynamics one;
///   - transverse (8): the rest, the decay of y, ẏ over one step (exactly 0 for a finite-time law
///     that settles within the step; ≈ e^{−ωT} polynomially weighted for a PD law).
/// The variational method needs a Lipschitz flow: a finite-time law is not differentiable on
/// y = ẏ = 0, where the orbit lies (`FeedbackLaw::differentiable_at`), so it is then reported
/// as not applicable with the reason, not as a number.
#include <Eigen/Core>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "stride/analysis/periodic_orbit.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/rabbit/rabbit_walker.hpp"

namespace stride::studies {

/// rtol 1e-10, atol 1e-12 (CVODE BDF with the walker's exact Jacobian).
hybrid::SimulatorOptions farrell_tight_solver();

/// Validated input of verify_farrell_gait. SI units.
struct FarrellVerificationOptions {
  /// ṡ(0) of the start on the zero-dynamics surface (`state_on_reference`) [1/s], > 0; e.g. eq. (27).
  double sdot_guess = 0.0;
  /// Integration settings of every simulation (orbit, monodromies, samples, convergence).
  hybrid::SimulatorOptions solver = farrell_tight_solver();
  double newton_tolerance = 1e-10;  ///< find_periodic_orbit's tolerance on the chart residual
  double max_return_time = 5.0;     ///< longest step of a map evaluation [s]
  /// Offset of every joint of q⁺ (alternating signs) for the convergence time [rad], > 0.
  double perturbation = 0.02;
  double convergence_threshold = 1e-10;  ///< |y|∞ below which y counts as converged [rad]
  /// Largest transverse part of the zero-dynamics eigenvector that identifies it (dimensionless).
  double zero_dynamics_tolerance = 1e-3;
  /// \throws std::invalid_argument "what: expected X, got Y" on out-of-range values.
  void validate() const;
};

/// Multipliers of one monodromy, classified (file comment).
struct FarrellMultipliers {
  Eigen::VectorXcd all;                               ///< the 11 chart multipliers, by |λ| descending
  std::optional<std::complex<double>> zero_dynamics;  ///< ≈ δ² (eq. (28)), if identified
  double zero_dynamics_transversality = 0.0;          ///< ‖(δy, δẏ)‖/‖δx‖ of its eigenvector
  std::vector<std::complex<double>> transverse;       ///< 8, by |λ| descending
  std::vector<std::complex<double>> structural;       ///< 2 (s⁻, ṡ⁻ forgotten by the reset)
  double spectral_radius = 0.0;
};

/// Whether the variational monodromy was computed.
enum class VariationalStatus {
  kComputed,
  kNotApplicable,  ///< the law is not differentiable on the orbit (finite-time law at y = ẏ = 0)
  kFailed,         ///< the augmented simulation failed (see the reason)
};

/// Result of verify_farrell_gait.
struct FarrellVerification {
  bool converged = false;
  std::string reason;             ///< why not, when not converged
  analysis::PeriodicOrbit orbit;  ///< on the impact section (finite-difference monodromy)
  Eigen::VectorXd pre_impact;     ///< x⁻ (12)
  Eigen::VectorXd post_impact;    ///< x⁺ = Δ(x⁻) (12), s = 0
  double zeta0 = 0.0;             ///< ζ at x⁺, ½ (d5 q̇⁺)² (compare eq. (26))
  double sdot0 = 0.0;             ///< ṡ⁺ [1/s] (compare eq. (27))
  double max_output_error = 0.0;  ///< |y|∞ at x⁻ [rad]: the orbit lies on y = 0

  FarrellMultipliers fd;  ///< finite differences
  VariationalStatus variational_status = VariationalStatus::kNotApplicable;
  std::string variational_reason;
  std::optional<FarrellMultipliers> variational;
  /// max_i |λ_i^FD − λ_i^var| over the multipliers sorted by |λ| (when both exist).
  std::optional<double> max_multiplier_difference;
  /// max_ij |M^FD − M^var|_ij / max(1, max_ij |M^var|_ij) of the chart monodromies.
  std::optional<double> max_monodromy_difference;

  int reset_kernel_dimension = 0;      ///< of ∂R/∂x⁻ on the section's tangent space (2)
  bool reset_kernel_is_phase = false;  ///< the kernel lies in span(e_s, e_ṡ)

  models::rabbit::RabbitStep step;                         ///< the orbit's step from x⁺, sampled
  double step_time = 0.0, step_length = 0.0, speed = 0.0;  ///< [s], [m], [m/s]
  double min_normal_force = 0.0;                           ///< min R_z [N]
  double max_friction_ratio = 0.0;                         ///< max |R_x/R_z|
  double fri_min = 0.0, fri_max = 0.0;                     ///< range of l (eq. (6)) [m]
  double min_clearance = 0.0;                              ///< min swing-ankle height inside the step [m]
  double cost_of_walking = 0.0;                            ///< C_w on the full model (eq. (31)) [J/m]
  std::vector<models::multibody::ContactViolation> violations;  ///< along the orbit and at its impact
  /// Time for |y|∞ to fall below convergence_threshold from x⁺ with q perturbed [s]; empty if it
  /// did not within the step.
  std::optional<double> convergence_time;
};

/// Verifies the walker's gait on the full model (file comment).
/// \throws std::invalid_argument on invalid options.
FarrellVerification verify_farrell_gait(const models::rabbit::RabbitWalker& walker,
                                        const FarrellVerificationOptions& options);

/// One point of the full-model ζ map.
struct ZetaReturn {
  double zeta0 = 0.0;           ///< ζ at s = 0 on the zero-dynamics surface
  std::optional<double> zeta1;  ///< ζ after one step (post-impact), if the step completed
  std::string failure;          ///< the guard or status that ended the step otherwise
};

/// The full-model ζ after one step from `state_on_reference(sdot_for_zeta(ζ0))` for each ζ0 (to
/// plot against φ(ζ0) = δ²(ζ0 − V(1)), eq. (25)). \throws std::invalid_argument for ζ0 < 0.
std::vector<ZetaReturn> zeta_returns(const models::rabbit::RabbitWalker& walker,
                                     const std::vector<double>& zeta0,
                                     const hybrid::SimulatorOptions& solver = farrell_tight_solver(),
                                     double max_step_time = 5.0);

}  // namespace stride::studies
