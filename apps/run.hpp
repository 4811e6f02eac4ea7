#pragma once
/// \file run.hpp
/// Running one scenario through the Simulator, and what the run produced.

#include <optional>
#include <string>

#include "scenario.hpp"
#include "stability.hpp"
#include "stride/hybrid/simulator.hpp"

namespace stride::cli {

/// A scenario and the outcome of simulating it from t0 = 0.
struct RunRecord {
  Scenario scenario;
  /// False when Simulator::run threw (a model callback failed); `error` says why and `result`
  /// is empty. A run that stops early (Zeno, solver failure, ...) is completed.
  bool completed = false;
  std::string error;
  hybrid::SimulationResult result;
  double wall_seconds = 0.0;  ///< elapsed real time of the simulation [s]
  /// The stability analysis of `stride report` (scenarios with [analysis]); empty otherwise.
  std::optional<StabilityRecord> stability;

  /// Name of mode `index` of the scenario's system ("?" if out of range).
  [[nodiscard]] std::string mode_name(int index) const;
  /// True when the run produced a result whose status is a failure (solver_failure,
  /// non_finite) or did not produce one at all.
  [[nodiscard]] bool failed() const;
};

/// True for the stop reasons that mean the numbers cannot be trusted: solver failure and
/// non-finite values. Zeno and the event limit are expected outcomes of some models.
bool is_failure(hybrid::StopReason reason);

/// Simulates `scenario` (initial mode and state from its model instance, t0 = 0, t_end and
/// options from the file). Never throws for a failed run: an exception of the simulator is
/// stored in RunRecord::error.
RunRecord run_scenario(const Scenario& scenario);

/// One line for people: "bouncing_ball: end_time (reached the end time), 13 events, final
/// time 3 s, 0.01 s wall".
std::string summary_line(const RunRecord& run);

}  // namespace stride::cli
