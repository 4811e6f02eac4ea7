#pragma once
/// \file registry.hpp
/// Named models with default parameters, so that scenario files and the command line can
/// build any shipped system from a name and a table of numbers.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/models/classic/bouncing_ball.hpp"
#include "stride/models/classic/impact_chain.hpp"
#include "stride/models/classic/rimless_wheel.hpp"

namespace stride::models {

/// Parameter name → value (SI units, as documented by each model's params struct).
using ParameterSet = std::map<std::string, double, std::less<>>;

/// A model built from parameters: the system, where it starts, and names for its states.
struct ModelInstance {
  std::shared_ptr<const hybrid::HybridSystem> system;
  std::string initial_mode;
  hybrid::Vector initial_state;
  std::vector<std::string> state_names;  ///< one per state of the initial mode
};

/// A registered model.
struct ModelInfo {
  std::string name;  ///< e.g. "classic.bouncing_ball"
  std::string description;
  ParameterSet defaults;                                   ///< every accepted parameter with its default
  std::function<ModelInstance(const ParameterSet&)> make;  ///< gets defaults merged with overrides
};

/// All shipped models, sorted by name.
const std::vector<ModelInfo>& model_registry();

/// The model called `name`. \throws std::invalid_argument naming the known models.
const ModelInfo& find_model(std::string_view name);

/// Defaults of `model` overridden by `overrides`.
/// \throws std::invalid_argument for a parameter the model does not have, or a NaN value.
ParameterSet merge_parameters(const ModelInfo& model, const ParameterSet& overrides);

/// A full parameter table (defaults merged with overrides) as the model's params struct.
/// \throws std::invalid_argument for a missing entry or a non-integer count.
BouncingBallParams bouncing_ball_params(const ParameterSet& p);
ImpactChainParams impact_chain_params(const ParameterSet& p);
RimlessWheelParams rimless_wheel_params(const ParameterSet& p);

/// Builds `name` with `overrides` applied to its defaults.
ModelInstance make_model(std::string_view name, const ParameterSet& overrides = {});

}  // namespace stride::models
