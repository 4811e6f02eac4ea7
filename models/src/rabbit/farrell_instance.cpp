#include "stride/models/rabbit/farrell_instance.hpp"

#include <memory>
#include <stdexcept>

#include "stride/models/rabbit/gait_design.hpp"
#include "stride/models/rabbit/rabbit_walker.hpp"
#include "stride/models/rabbit/time_scaling.hpp"
#include "stride/models/rabbit/zero_dynamics.hpp"

namespace stride::models::rabbit {

const ParameterSchema<FarrellWalkerParams>& farrell_walker_schema() {
  using P = FarrellWalkerParams;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("rabbit.farrell")
          .real("stiffness", &P::stiffness, "N m/rad", "ankle spring K (Farrell eq. (2))", 0.0, 1e4)
          .real("offset", &P::offset, "rad", "spring offset q0 of q_a", 0.0, 7.0)
          .real("speed", &P::speed, "m/s", "design speed of the seed motion", kPositive, 5.0)
          .real("zeta_scale", &P::zeta_scale, "", "start at zeta(0) = zeta_scale * zeta*(0) (eq. (26))",
                kPositive, 100.0)
          .real("perturbation", &P::perturbation, "rad", "offset of the stance hip q1 at the start", -0.5,
                0.5);
  return schema;
}

ModelInstance make_farrell_walker_instance(const FarrellWalkerParams& p) {
  RabbitParams rp;
  rp.stiffness = p.stiffness;
  rp.offset = p.offset;
  auto model = std::make_shared<const RabbitModel>(rp);
  const Eigen::VectorXd params = seed_parameters(RabbitModel(), p.speed);
  const ReferenceMotion reference = reference_from_parameters(*model, params);
  const GaitProfile<double> g = evaluate_parameters(*model, params);
  if (!g.exists())
    throw std::invalid_argument(
        "rabbit.farrell: the seed motion has no periodic orbit with K = " + std::to_string(p.stiffness) +
        " N m/rad, q0 = " + std::to_string(p.offset) + " rad: " + to_string(g.status) + " " + g.message);
  auto walker = std::make_shared<const RabbitWalker>(model, reference, default_time_scaling_law());
  ModelInstance m;
  // The system's callbacks refer to the walker: keep it alive with the system (aliasing).
  m.system = std::shared_ptr<const hybrid::HybridSystem>(walker, walker->system().get());
  m.initial_mode = kRabbitStanceMode;
  m.initial_state = walker->state_on_reference(walker->sdot_for_zeta(p.zeta_scale * g.zeta_star));
  m.initial_state[0] += p.perturbation;
  m.state_names = {"q1", "q2", "q3", "q4", "q5", "qd1", "qd2", "qd3", "qd4", "qd5", "s", "sdot"};
  return m;
}

}  // namespace stride::models::rabbit
