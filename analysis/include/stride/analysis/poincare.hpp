#pragma once
/// \file poincare.hpp
/// Numerical Poincaré maps of a hybrid system, computed by full simulation.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stride/hybrid/simulator.hpp"

namespace stride::analysis {

/// A Poincaré section.
///
/// - **Event section** (`guard` set): the section is the guard surface S = {g = 0} of guard
///   `guard` of mode `mode`; section states are the *pre-event* states x⁻ ∈ S. The map applies
///   the guard's transition (reset, target mode) and flows until the guard fires again.
/// - **Hypersurface section** (`surface` set, `guard` empty): S = {h(x) = 0} in mode `mode`,
///   crossed in `direction`; added to the mode as a pass-through guard (no reset).
///
/// The chart drops coordinate `chart_drop` of the state (−1: the coordinate with the largest
/// |∂g/∂x_i| at the point being charted); `from_chart` restores it by solving g = 0.
struct Section {
  std::string mode;
  std::string guard;
  hybrid::ScalarFunction surface;
  hybrid::VectorFunction surface_gradient;  ///< optional ∂h/∂x
  hybrid::Crossing direction = hybrid::Crossing::kEither;
  int chart_drop = -1;

  /// The event section of guard `guard` of mode `mode`.
  static Section event(std::string mode, std::string guard) {
    Section s;
    s.mode = std::move(mode);
    s.guard = std::move(guard);
    return s;
  }
  /// The hypersurface h(t, x) = 0 in mode `mode`, crossed in `direction`.
  static Section hypersurface(std::string mode, hybrid::ScalarFunction h, hybrid::Crossing direction) {
    Section s;
    s.mode = std::move(mode);
    s.surface = std::move(h);
    s.direction = direction;
    return s;
  }
};

/// Why a Poincaré map has no value.
enum class ReturnFailure {
  kNone,           ///< returned
  kFell,           ///< a failure guard fired (see PoincareOptions::failure_guards)
  kNoReturn,       ///< no return within max_time or the event limit
  kZeno,           ///< events accumulated
  kNonFinite,      ///< NaN/Inf in a flow, guard or reset
  kSolverFailure,  ///< the integrator failed
};
std::string_view to_string(ReturnFailure failure);

/// Settings of a Poincaré map evaluation.
struct PoincareOptions {
  hybrid::SimulatorOptions simulator;
  int crossings = 1;        ///< k: map to the k-th next crossing (period-k maps)
  double max_time = 100.0;  ///< per crossing [s]
  /// Names of guards (in any mode) that mean the system fell: they end a return with kFell.
  std::vector<std::string> failure_guards;
  void validate() const;
};

/// The outcome of one map evaluation.
struct PoincareReturn {
  ReturnFailure failure = ReturnFailure::kNone;
  std::string message;
  hybrid::Vector state;      ///< the state at the k-th crossing (full coordinates), if returned
  double return_time = 0.0;  ///< time from the start to the k-th crossing
  int events = 0;            ///< events passed, the section crossings included
  /// The guard that ended a failed return, typed (never parse `message`): for kFell the failure
  /// guard that fired; for kZeno, and kNoReturn by the event limit, the guard of the last event;
  /// for kNonFinite the guard whose reset returned NaN/Inf (hybrid::SimulationStatus::guard).
  /// Empty when the map returned or nothing guard-related ended it.
  std::optional<int> guard;  ///< index in the guard list of mode `guard_mode` (section system)
  std::string guard_name;    ///< name of `guard` ("" when empty)
  int guard_mode = -1;       ///< the mode `guard` belongs to; −1 when empty
  [[nodiscard]] bool ok() const { return failure == ReturnFailure::kNone; }
};

/// P: S → S by simulation. Holds a Simulator (its workspace), so use one per thread.
class PoincareMap {
 public:
  /// \throws std::invalid_argument for an unknown mode/guard or a section without guard and
  ///   surface.
  PoincareMap(std::shared_ptr<const hybrid::HybridSystem> system, Section section,
              PoincareOptions options = {});

  /// Maps a section state (full coordinates, in the section's mode) to its k-th return.
  /// \throws std::invalid_argument if x has the wrong dimension or is not finite.
  PoincareReturn evaluate(const hybrid::Vector& x, double t0 = 0.0);

  /// Residual g(x) of the section constraint (0 on the section).
  [[nodiscard]] double constraint(const hybrid::Vector& x) const;
  /// ∇g(x) (the guard's gradient, or central differences).
  [[nodiscard]] hybrid::Vector constraint_gradient(const hybrid::Vector& x) const;
  /// The coordinate the chart drops at x.
  [[nodiscard]] int dropped_coordinate(const hybrid::Vector& x) const;
  /// Section coordinates: x without the dropped coordinate (fixed by `reference`).
  [[nodiscard]] hybrid::Vector to_chart(const hybrid::Vector& x) const;
  /// Back to full coordinates: inserts the dropped coordinate, solving g = 0 by Newton from
  /// the value it has in `reference`. \throws std::runtime_error if that does not converge.
  [[nodiscard]] hybrid::Vector from_chart(const hybrid::Vector& z) const;
  /// Fixes the chart (dropped coordinate and starting value) at a point of the section; `drop`
  /// ≥ 0 forces the dropped coordinate (else Section::chart_drop or the largest |∂g/∂x_i| at x).
  void set_reference(const hybrid::Vector& x, int drop = -1);
  [[nodiscard]] const hybrid::Vector& reference() const { return reference_; }
  /// The coordinate the current chart drops (fixed by set_reference).
  [[nodiscard]] int chart_drop() const { return drop_; }

  [[nodiscard]] int dimension() const { return dimension_; }
  [[nodiscard]] int chart_dimension() const { return dimension_ - 1; }
  [[nodiscard]] int section_mode() const { return mode_; }
  [[nodiscard]] int section_guard() const { return guard_; }
  /// The system the map simulates (the user's, with the section and failure guards made
  /// terminal).
  [[nodiscard]] const std::shared_ptr<const hybrid::HybridSystem>& system() const { return system_; }
  [[nodiscard]] const std::shared_ptr<const hybrid::HybridSystem>& original_system() const {
    return original_;
  }
  [[nodiscard]] const PoincareOptions& options() const { return options_; }
  [[nodiscard]] bool is_event_section() const { return event_section_; }

 private:
  std::shared_ptr<const hybrid::HybridSystem> original_;
  std::shared_ptr<const hybrid::HybridSystem> system_;
  Section section_;
  PoincareOptions options_;
  std::unique_ptr<hybrid::Simulator> simulator_;
  int mode_ = 0;
  int guard_ = 0;
  int dimension_ = 0;
  bool event_section_ = true;
  int drop_ = 0;
  hybrid::Vector reference_;
};

/// Builds the map's internal system: a copy of `system` in which the section guard (added as
/// a pass-through guard for a hypersurface section) and the failure guards are terminal.
/// Exposed for the variational machinery. Sets `mode`, `guard` to the section's indices.
std::shared_ptr<const hybrid::HybridSystem> make_section_system(
    const hybrid::HybridSystem& system, const Section& section,
    const std::vector<std::string>& failure_guards, int& mode, int& guard);

}  // namespace stride::analysis
