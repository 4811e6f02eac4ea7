#pragma once
/// \file guard.hpp
/// Guards: the witness functions whose zero crossings trigger transitions.

#include <string>

#include "stride/hybrid/types.hpp"

namespace stride::hybrid {

/// Which sign change of g(t, x) counts as a crossing.
enum class Crossing {
  kRising,   ///< g goes from negative to positive
  kFalling,  ///< g goes from positive to negative
  kEither,   ///< both
};

/// A guard of a mode: when g(t, x) crosses zero in `direction`, the transition to
/// `target_mode` fires and the state is reset, x⁺ = R(t, x⁻).
///
/// Semantics (documented in README "Event semantics"):
/// - the event state x⁻ is the state at the located root, just past the crossing;
/// - when several guards cross within `SimulatorOptions::simultaneity_tolerance` of each
///   other, all are reported in the event and the one taken is the highest `priority`,
///   then the lowest index in the mode's guard list;
/// - right after a reset (or at t0) a guard sitting at zero, or within
///   `SimulatorOptions::rearm_tolerance` on the wrong side, is not fired: it is re-armed
///   once it takes the sign of its initial motion;
/// - a terminal guard ends the run after its (optional) reset;
/// - a `constraint` guard already violated when a segment starts fires at the start time;
/// - a lone crossing of a guard with no reset and no mode change is logged without
///   restarting the integrator (a pure observation, e.g. a Poincaré section).
///
/// The optional derivatives feed saltation matrices in the analysis layer.
struct Guard {
  std::string name;
  ScalarFunction function;  ///< g(t, x); required
  Crossing direction = Crossing::kEither;
  std::string target_mode;  ///< empty: stay in the same mode
  ResetFunction reset;      ///< empty: identity (target must have the same dimension)
  int priority = 0;         ///< higher wins among simultaneous crossings
  bool terminal = false;    ///< end the run when this guard fires
  /// The guard states a constraint that must hold, g ≥ 0 (kFalling) or g ≤ 0 (kRising), e.g. a
  /// contact force that must stay unilateral. Such a guard also fires at the start of a
  /// segment (t0 of the run, or right after a reset) when g is already beyond
  /// `rearm_tolerance` on the forbidden side — a violation that no crossing would reveal
  /// (e.g. a friction cone left by the impact itself). Ignored for kEither.
  bool constraint = false;
  VectorFunction gradient;         ///< optional ∂g/∂x (size n of the mode)
  ScalarFunction time_derivative;  ///< optional ∂g/∂t (zero when absent and gradient given)
  MatrixFunction reset_jacobian;   ///< optional ∂R/∂x (n_target × n)
};

}  // namespace stride::hybrid
