#include "stride/models/registry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stride/models/classic/bouncing_ball.hpp"
#include "stride/models/classic/impact_chain.hpp"
#include "stride/models/classic/rimless_wheel.hpp"

namespace stride::models {
namespace {

ModelInfo bouncing_ball_info() {
  ModelInfo info;
  info.name = "classic.bouncing_ball";
  info.description = "ball dropped onto a rigid floor with restitution e (states: height, velocity)";
  const BouncingBallParams d;
  info.defaults = {
      {"gravity", d.gravity}, {"restitution", d.restitution}, {"height", d.height}, {"velocity", d.velocity}};
  info.make = [](const ParameterSet& p) {
    BouncingBallParams params;
    params.gravity = p.at("gravity");
    params.restitution = p.at("restitution");
    params.height = p.at("height");
    params.velocity = p.at("velocity");
    ModelInstance m;
    m.system = std::make_shared<const hybrid::HybridSystem>(make_bouncing_ball(params));
    m.initial_mode = "flight";
    m.initial_state = bouncing_ball_initial_state(params);
    m.state_names = {"height", "velocity"};
    return m;
  };
  return info;
}

ModelInfo impact_chain_info() {
  ModelInfo info;
  info.name = "classic.impact_chain";
  info.description = "chain of N impacting, anchored, coupled oscillators (Newton's cradle), sparse";
  const ImpactChainParams d;
  info.defaults = {{"balls", d.balls},
                   {"mass", d.mass},
                   {"k_anchor", d.k_anchor},
                   {"k_coupling", d.k_coupling},
                   {"damping", d.damping},
                   {"restitution", d.restitution},
                   {"gap", d.gap},
                   {"kick", d.kick},
                   {"amplitude", d.amplitude}};
  info.make = [](const ParameterSet& p) {
    ImpactChainParams params;
    const double balls = p.at("balls");
    if (balls != std::floor(balls) || balls < 2 || balls > 1e6) {
      throw std::invalid_argument("impact chain: 'balls' must be an integer >= 2, got " +
                                  std::to_string(balls));
    }
    params.balls = static_cast<int>(balls);
    params.mass = p.at("mass");
    params.k_anchor = p.at("k_anchor");
    params.k_coupling = p.at("k_coupling");
    params.damping = p.at("damping");
    params.restitution = p.at("restitution");
    params.gap = p.at("gap");
    params.kick = p.at("kick");
    params.amplitude = p.at("amplitude");
    ModelInstance m;
    m.system = std::make_shared<const hybrid::HybridSystem>(make_impact_chain(params));
    m.initial_mode = "chain";
    m.initial_state = impact_chain_initial_state(params);
    for (int i = 0; i < params.balls; ++i) {
      m.state_names.push_back("u" + std::to_string(i));
      m.state_names.push_back("v" + std::to_string(i));
    }
    return m;
  };
  return info;
}

ModelInfo rimless_wheel_info() {
  ModelInfo info;
  info.name = "classic.rimless_wheel";
  info.description = "rimless wheel rolling down a slope (states: stance angle, angular velocity)";
  const RimlessWheelParams d;
  info.defaults = {{"gravity", d.gravity},
                   {"length", d.length},
                   {"spokes", d.spokes},
                   {"slope", d.slope},
                   {"angular_velocity", 1.2}};
  info.make = [](const ParameterSet& p) {
    RimlessWheelParams params;
    params.gravity = p.at("gravity");
    params.length = p.at("length");
    const double spokes = p.at("spokes");
    if (spokes != std::floor(spokes) || spokes < 3 || spokes > 1000) {
      throw std::invalid_argument("rimless wheel: 'spokes' must be an integer >= 3, got " + std::to_string(spokes));
    }
    params.spokes = static_cast<int>(spokes);
    params.slope = p.at("slope");
    ModelInstance m;
    m.system = std::make_shared<const hybrid::HybridSystem>(make_rimless_wheel(params));
    m.initial_mode = "stance";
    // Just after an impact: the new stance spoke at γ − α, rolling forwards.
    m.initial_state = hybrid::Vector{{params.slope - params.half_angle(), p.at("angular_velocity")}};
    m.state_names = {"theta", "theta_dot"};
    return m;
  };
  return info;
}

}  // namespace

const std::vector<ModelInfo>& model_registry() {
  static const std::vector<ModelInfo> registry = [] {
    std::vector<ModelInfo> r{bouncing_ball_info(), impact_chain_info(), rimless_wheel_info()};
    std::sort(r.begin(), r.end(), [](const ModelInfo& a, const ModelInfo& b) { return a.name < b.name; });
    return r;
  }();
  return registry;
}

const ModelInfo& find_model(std::string_view name) {
  for (const ModelInfo& m : model_registry()) {
    if (m.name == name) return m;
  }
  std::string known;
  for (const ModelInfo& m : model_registry()) known += (known.empty() ? "" : ", ") + m.name;
  throw std::invalid_argument("unknown model '" + std::string(name) + "' (known: " + known + ")");
}

ParameterSet merge_parameters(const ModelInfo& model, const ParameterSet& overrides) {
  ParameterSet merged = model.defaults;
  for (const auto& [key, value] : overrides) {
    auto it = merged.find(key);
    if (it == merged.end()) {
      std::string known;
      for (const auto& [k, v] : model.defaults) known += (known.empty() ? "" : ", ") + k;
      throw std::invalid_argument("model '" + model.name + "' has no parameter '" + key +
                                  "' (parameters: " + known + ")");
    }
    if (std::isnan(value)) {
      throw std::invalid_argument("parameter '" + key + "' of model '" + model.name + "' is NaN");
    }
    it->second = value;
  }
  return merged;
}

ModelInstance make_model(std::string_view name, const ParameterSet& overrides) {
  const ModelInfo& info = find_model(name);
  return info.make(merge_parameters(info, overrides));
}

}  // namespace stride::models
