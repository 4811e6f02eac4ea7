#include "stride/models/registry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stride/models/classic/bouncing_ball.hpp"
#include "stride/models/classic/impact_chain.hpp"
#include "stride/models/classic/rimless_wheel.hpp"
#include "stride/models/hzd/walker_model.hpp"
#include "stride/models/slip/slip_registry.hpp"

namespace stride::models {
namespace {

double entry(const ParameterSet& p, const char* key) {
  auto it = p.find(key);
  if (it == p.end()) throw std::invalid_argument(std::string("missing model parameter '") + key + "'");
  return it->second;
}

int count_entry(const ParameterSet& p, const char* key, int min, int max) {
  const double v = entry(p, key);
  if (v != std::floor(v) || v < min || v > max) {
    throw std::invalid_argument(std::string("'") + key + "' must be an integer in [" + std::to_string(min) +
                                ", " + std::to_string(max) + "], got " + std::to_string(v));
  }
  return static_cast<int>(v);
}

}  // namespace

BouncingBallParams bouncing_ball_params(const ParameterSet& p) {
  BouncingBallParams params;
  params.gravity = entry(p, "gravity");
  params.restitution = entry(p, "restitution");
  params.height = entry(p, "height");
  params.velocity = entry(p, "velocity");
  return params;
}

ImpactChainParams impact_chain_params(const ParameterSet& p) {
  ImpactChainParams params;
  params.balls = count_entry(p, "balls", 2, 1000000);
  params.mass = entry(p, "mass");
  params.k_anchor = entry(p, "k_anchor");
  params.k_coupling = entry(p, "k_coupling");
  params.damping = entry(p, "damping");
  params.restitution = entry(p, "restitution");
  params.gap = entry(p, "gap");
  params.kick = entry(p, "kick");
  params.amplitude = entry(p, "amplitude");
  return params;
}

RimlessWheelParams rimless_wheel_params(const ParameterSet& p) {
  RimlessWheelParams params;
  params.gravity = entry(p, "gravity");
  params.length = entry(p, "length");
  params.spokes = count_entry(p, "spokes", 3, 1000);
  params.slope = entry(p, "slope");
  return params;
}

namespace {

ModelInfo bouncing_ball_info() {
  ModelInfo info;
  info.name = "classic.bouncing_ball";
  info.description = "ball dropped onto a rigid floor with restitution e (states: height, velocity)";
  const BouncingBallParams d;
  info.defaults = {
      {"gravity", d.gravity}, {"restitution", d.restitution}, {"height", d.height}, {"velocity", d.velocity}};
  info.make = [](const ParameterSet& p) {
    const BouncingBallParams params = bouncing_ball_params(p);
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
    const ImpactChainParams params = impact_chain_params(p);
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
    const RimlessWheelParams params = rimless_wheel_params(p);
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
    std::vector<ModelInfo> r{bouncing_ball_info(),
                             impact_chain_info(),
                             rimless_wheel_info(),
                             hzd::walker_model_info("bauer"),
                             hzd::walker_model_info("rabbit"),
                             slip::slip_passive_info(),
                             slip::slip_vslip_info(),
                             slip::slip_feet_info(),
                             slip::slip_knees_info()};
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
