#pragma once
/// \file registry.hpp
/// Named models with declared parameters, so that scenario files and the command line can build
/// any shipped system from a name and a table of numbers. Every entry is made in registry.cpp
/// from the schemas of its params structs (parameters.hpp): its defaults, its field list (the
/// `stride models` listing) and the reading of a table into the structs all come from them.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/models/classic/bouncing_ball.hpp"
#include "stride/models/classic/impact_chain.hpp"
#include "stride/models/classic/rimless_wheel.hpp"
#include "stride/models/parameters.hpp"

namespace stride::models {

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
  ParameterSet defaults;          ///< every accepted parameter with its default
  std::vector<FieldInfo> fields;  ///< the same parameters in declaration order: unit, doc, bounds
  /// Builds the model from a full table (defaults merged with overrides, see merge_parameters).
  /// \throws std::invalid_argument for values the schema or the model rejects.
  std::function<ModelInstance(const ParameterSet&)> make;
};

/// All shipped models, sorted by name.
const std::vector<ModelInfo>& model_registry();

/// The model called `name`. \throws std::invalid_argument naming the known models.
const ModelInfo& find_model(std::string_view name);

/// Defaults of `model` overridden by `overrides`, each checked against its field (check_field).
/// \throws std::invalid_argument "model '<name>' has no parameter 'x' (parameters: ...)" for a
///   parameter the model does not have, or check_field's message for a NaN, non-integer count or
///   out-of-bounds value.
ParameterSet merge_parameters(const ModelInfo& model, const ParameterSet& overrides);

/// The params struct from a parameter table (a model's full table: keys of other structs, e.g.
/// the rimless wheel's angular_velocity, are ignored; missing fields keep their defaults), then
/// validate(). \throws std::invalid_argument for invalid values.
BouncingBallParams bouncing_ball_params(const ParameterSet& p);
ImpactChainParams impact_chain_params(const ParameterSet& p);
RimlessWheelParams rimless_wheel_params(const ParameterSet& p);

/// Builds `name` with `overrides` applied to its defaults.
ModelInstance make_model(std::string_view name, const ParameterSet& overrides = {});

}  // namespace stride::models
