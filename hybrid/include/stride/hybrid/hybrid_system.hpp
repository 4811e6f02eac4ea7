#pragma once
/// \file hybrid_system.hpp
/// The immutable description of a hybrid automaton: named modes with flows and guards.

#include <string>
#include <string_view>
#include <vector>

#include "stride/hybrid/flow.hpp"
#include "stride/hybrid/guard.hpp"

namespace stride::hybrid {

/// A discrete mode: a state dimension, a continuous flow and the guards it owns.
struct Mode {
  std::string name;
  int dimension = 0;
  Flow flow;
  std::vector<Guard> guards;
};

/// A hybrid automaton (Drake's System / Pinocchio's Model): constant after construction.
/// All integrator memory lives in a `Simulator`, so one system can be shared by many
/// simulators on many threads.
class HybridSystem {
 public:
  /// Validates the modes (unique non-empty names, positive dimensions, a flow in every mode,
  /// a function in every guard, existing target modes, identity resets only between modes of
  /// equal dimension) and resolves target names to indices.
  /// \throws std::invalid_argument with a message naming the offending mode/guard.
  explicit HybridSystem(std::vector<Mode> modes);

  [[nodiscard]] int num_modes() const { return static_cast<int>(modes_.size()); }
  [[nodiscard]] const Mode& mode(int index) const;
  /// Index of the mode called `name`. \throws std::invalid_argument if there is none.
  [[nodiscard]] int mode_index(std::string_view name) const;
  /// Index of the mode that guard `guard` of mode `mode` leads to.
  [[nodiscard]] int target_of(int mode, int guard) const;
  /// Index of the guard called `name` in mode `mode`, or -1.
  [[nodiscard]] int guard_index(int mode, std::string_view name) const;
  [[nodiscard]] const std::vector<Mode>& modes() const { return modes_; }

 private:
  std::vector<Mode> modes_;
  std::vector<std::vector<int>> targets_;
};

}  // namespace stride::hybrid
