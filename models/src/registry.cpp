// The model registry: every shipped model, its description, the schemas its table is read with
// and the builder it is made by, in one place.

#include "stride/models/registry.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "stride/models/hzd/walker_model.hpp"
#include "stride/models/rabbit/farrell_instance.hpp"
#include "stride/models/slip/slip_registry.hpp"

namespace stride::models {

BouncingBallParams bouncing_ball_params(const ParameterSet& p) {
  const BouncingBallParams params = bouncing_ball_schema().pick(p);
  params.validate();
  return params;
}

ImpactChainParams impact_chain_params(const ParameterSet& p) {
  const ImpactChainParams params = impact_chain_schema().pick(p);
  params.validate();
  return params;
}

RimlessWheelParams rimless_wheel_params(const ParameterSet& p) {
  const RimlessWheelParams params = rimless_wheel_schema().pick(p);
  params.validate();
  return params;
}

namespace {

/// A registry entry whose table is read with `schema` (owner "model '<name>'") on top of `base`
/// and built by `build`.
template <class P>
ModelInfo registered(std::string name, std::string description, const ParameterSchema<P>& schema,
                     std::function<ModelInstance(const P&)> build, P base = P{}) {
  auto shared = std::make_shared<const ParameterSchema<P>>(schema);
  ModelInfo info;
  info.name = std::move(name);
  info.description = std::move(description);
  info.defaults = shared->defaults(base);
  info.fields = shared->fields(base);
  info.make = [shared, build = std::move(build), base = std::move(base)](const ParameterSet& p) {
    return build(shared->read(p, base));
  };
  return info;
}

template <class P>
ParameterSchema<P> schema_of(std::string_view model) {
  return ParameterSchema<P>("model '" + std::string(model) + "'");
}

ModelInfo bouncing_ball_info() {
  constexpr std::string_view name = "classic.bouncing_ball";
  return registered<BouncingBallParams>(
      std::string(name), "ball dropped onto a rigid floor with restitution e (states: height, velocity)",
      schema_of<BouncingBallParams>(name).include(bouncing_ball_schema()),
      [](const BouncingBallParams& params) {
        ModelInstance m;
        m.system = std::make_shared<const hybrid::HybridSystem>(make_bouncing_ball(params));
        m.initial_mode = "flight";
        m.initial_state = bouncing_ball_initial_state(params);
        m.state_names = {"height", "velocity"};
        return m;
      });
}

ModelInfo impact_chain_info() {
  constexpr std::string_view name = "classic.impact_chain";
  return registered<ImpactChainParams>(
      std::string(name), "chain of N impacting, anchored, coupled oscillators (Newton's cradle), sparse",
      schema_of<ImpactChainParams>(name).include(impact_chain_schema()), [](const ImpactChainParams& params) {
        ModelInstance m;
        m.system = std::make_shared<const hybrid::HybridSystem>(make_impact_chain(params));
        m.initial_mode = "chain";
        m.initial_state = impact_chain_initial_state(params);
        for (int i = 0; i < params.balls; ++i) {
          m.state_names.push_back("u" + std::to_string(i));
          m.state_names.push_back("v" + std::to_string(i));
        }
        return m;
      });
}

/// The rimless wheel with the start of its simulated run.
struct RimlessWheelModelParams {
  RimlessWheelParams wheel;
  RimlessWheelStart start;
};

ModelInfo rimless_wheel_info() {
  constexpr std::string_view name = "classic.rimless_wheel";
  using P = RimlessWheelModelParams;
  return registered<P>(std::string(name),
                       "rimless wheel rolling down a slope (states: stance angle, angular velocity)",
                       schema_of<P>(name)
                           .include(&P::wheel, rimless_wheel_schema())
                           .include(&P::start, rimless_wheel_start_schema()),
                       [](const P& p) {
                         ModelInstance m;
                         m.system = std::make_shared<const hybrid::HybridSystem>(make_rimless_wheel(p.wheel));
                         m.initial_mode = "stance";
                         m.initial_state = rimless_wheel_start_state(p.wheel, p.start);
                         m.state_names = {"theta", "theta_dot"};
                         return m;
                       });
}

ModelInfo walker_info(std::string_view robot, std::string_view title) {
  const std::string name = "hzd." + std::string(robot);
  using P = hzd::WalkerParameters;
  return registered<P>(
      name,
      std::string(title) + " under IO-linearizing HZD control on its test gait (states: q0..q4, qd0..qd4)",
      schema_of<P>(name).include(hzd::walker_schema()),
      [robot = std::string(robot)](const P& p) { return hzd::make_walker_instance(robot, p); },
      hzd::walker_parameters(robot));
}

ModelInfo rabbit_farrell_info() {
  using P = rabbit::FarrellWalkerParams;
  return registered<P>(
      "rabbit.farrell",
      "Farrell: RABBIT with massless feet and an ankle spring under time-scaling control on the "
      "seed motion (states: q1..q5, qd1..qd5, s, sdot)",
      schema_of<P>("rabbit.farrell").include(rabbit::farrell_walker_schema()),
      rabbit::make_farrell_walker_instance);
}

ModelInfo slip_passive_info() {
  constexpr std::string_view name = "slip.passive";
  using P = slip::PassiveSlipModelParams;
  return registered<P>(
      std::string(name),
      "Visser et al. passive bipedal SLIP (Sec. II), started at mid-stance of its natural gait "
      "(states: xi = q1 - c1, q2, p1, p2; double support adds d = c2 - c1)",
      schema_of<P>(name)
          .include(&P::slip, slip::slip_mechanics_schema())
          .include(&P::gait, slip::passive_gait_choice_schema())
          .include(&P::start, slip::slip_start_schema()),
      slip::make_passive_slip_instance);
}

ModelInfo slip_vslip_info() {
  constexpr std::string_view name = "slip.vslip";
  using P = slip::VslipModelParams;
  return registered<P>(
      std::string(name),
      "Visser et al. V-SLIP (Sec. III) under the Proposition 1 controller on a 16-harmonic "
      "Fourier reference of the passive gait (states: q1, q2, p1, p2, c1 [, c2], W_port, W_abs)",
      schema_of<P>(name)
          .include(&P::slip, slip::slip_params_schema())
          .include(&P::reference, slip::reference_fit_schema())
          .include(&P::gait, slip::passive_gait_choice_schema())
          .include(&P::start, slip::slip_start_schema()),
      slip::make_vslip_instance);
}

ModelInfo slip_feet_info() {
  constexpr std::string_view name = "slip.feet";
  using P = slip::FeetModelParams;
  return registered<P>(
      std::string(name),
      "Visser et al. V-SLIP with feet (Sec. IV) under the Proposition 2 controller, started just "
      "after a lift-off of the reference (states: q1, q2, q3, p1, p2, p3, c, sigma, q3_lo, W_abs, "
      "W_port, E_td, E_lo, X; double support: q1, q2, p1, p2, c_r, c_f + audit)",
      schema_of<P>(name)
          .include(&P::feet, slip::vslip_feet_schema())
          .include(&P::reference, slip::reference_fit_schema())
          .include(&P::gait, slip::passive_gait_choice_schema())
          .include(&P::start, slip::slip_start_schema()),
      slip::make_feet_instance);
}

ModelInfo slip_knees_info() {
  constexpr std::string_view name = "slip.knees";
  using P = slip::KneesModelParams;
  return registered<P>(
      std::string(name),
      "Visser et al. V-SLIP with knees (Sec. V) under the Proposition 3 controller, started just "
      "after a lift-off of the reference (states: q1, q2, q3, q4, p1, p2, p3, p4, c, sigma, q3_lo, "
      "q4_lo + audit)",
      schema_of<P>(name)
          .include(&P::knees, slip::vslip_knees_schema())
          .include(&P::reference, slip::reference_fit_schema())
          .include(&P::gait, slip::passive_gait_choice_schema())
          .include(&P::start, slip::slip_start_schema()),
      slip::make_knees_instance);
}

}  // namespace

const std::vector<ModelInfo>& model_registry() {
  static const std::vector<ModelInfo> registry = [] {
    std::vector<ModelInfo> r{bouncing_ball_info(),
                             impact_chain_info(),
                             rimless_wheel_info(),
                             walker_info("bauer", "Bauer2016 5-link biped (80 kg, 1.80 m)"),
                             walker_info("rabbit", "RABBIT 5-link biped"),
                             rabbit_farrell_info(),
                             slip_passive_info(),
                             slip_vslip_info(),
                             slip_feet_info(),
                             slip_knees_info()};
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
  const std::string owner = "model '" + model.name + "'";
  ParameterSet merged = model.defaults;
  for (const auto& [key, value] : overrides) {
    const FieldInfo* field = find_field(model.fields, key);
    if (field == nullptr) throw_unknown_parameter(owner, key, model.fields);
    check_field(*field, value, owner);
    merged[key] = value;
  }
  return merged;
}

ModelInstance make_model(std::string_view name, const ParameterSet& overrides) {
  const ModelInfo& info = find_model(name);
  return info.make(merge_parameters(info, overrides));
}

}  // namespace stride::models
