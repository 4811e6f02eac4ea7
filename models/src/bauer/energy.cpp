#include "stride/models/bauer/energy.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::models::bauer {

void ActuatorModel::validate() const {
  if (!std::isfinite(c_stat) || c_stat < 0.0)
    throw std::invalid_argument("ActuatorModel: c_stat: expected a finite value >= 0 [W/(N m)^2], got " +
                                std::to_string(c_stat));
}

}  // namespace stride::models::bauer
