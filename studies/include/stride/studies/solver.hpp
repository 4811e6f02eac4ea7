#pragma once
/// \file solver.hpp
/// How integrator settings reach a study's simulations. A study starts from its scenario's
/// [solver] settings (`base`); a computation that deliberately needs other tolerances names them
/// as a study option (a ToleranceOverride, 0 = the scenario's), and every simulation of the study
/// takes its settings from `SolverLog::options`, which also records them, so the result says
/// which settings each computation used.

#include <string>
#include <vector>

#include "stride/hybrid/simulator.hpp"

namespace stride::studies {

/// A named deviation from the scenario's tolerances for one computation of a study.
/// rtol = 0 keeps the scenario's rtol and atol; atol = 0 with rtol > 0 takes atol = rtol / 10.
struct ToleranceOverride {
  double rtol = 0.0;
  double atol = 0.0;
  /// \throws std::invalid_argument for a negative or non-finite value, or rtol ≥ 1 (`name` in the message).
  void validate(const std::string& name) const;
};

/// One computation's integrator settings, as recorded by SolverLog.
struct SolverUse {
  std::string purpose;  ///< e.g. "orbit", "basin", "walk"
  double rtol = 0.0;
  double atol = 0.0;
  hybrid::Backend backend = hybrid::Backend::kCvode;
  bool overridden = false;  ///< true when a ToleranceOverride replaced the scenario's tolerances
};

/// Hands out simulator settings (the scenario's, or with a named override) and records them.
class SolverLog {
 public:
  explicit SolverLog(hybrid::SimulatorOptions base) : base_(std::move(base)) {}
  /// The settings for `purpose`: the base with `override_tolerances` applied (if set).
  hybrid::SimulatorOptions options(const std::string& purpose,
                                   const ToleranceOverride& override_tolerances = {});
  [[nodiscard]] const std::vector<SolverUse>& uses() const { return uses_; }
  [[nodiscard]] const hybrid::SimulatorOptions& base() const { return base_; }

 private:
  hybrid::SimulatorOptions base_;
  std::vector<SolverUse> uses_;
};

}  // namespace stride::studies
