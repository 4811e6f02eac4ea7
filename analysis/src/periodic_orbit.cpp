#include "stride/analysis/periodic_orbit.hpp"

#include <Eigen/LU>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace stride::analysis {

using hybrid::Matrix;
using hybrid::Vector;

void OrbitOptions::validate() const {
  if (max_iterations < 1) throw std::invalid_argument("OrbitOptions: max_iterations must be >= 1");
  if (!(tolerance > 0.0)) throw std::invalid_argument("OrbitOptions: tolerance must be positive");
  if (max_halvings < 0) throw std::invalid_argument("OrbitOptions: max_halvings must be >= 0");
}

namespace {

MapJacobian jacobian(PoincareMap& map, const Vector& x, JacobianMethod method) {
  return method == JacobianMethod::kVariational ? jacobian_variational(map, x)
                                                : jacobian_finite_differences(map, x);
}

double scaled_norm(const Vector& r, const Vector& z) {
  return r.lpNorm<Eigen::Infinity>() / std::max(1.0, z.lpNorm<Eigen::Infinity>());
}

}  // namespace

namespace detail {
/// KINSOL's Newton on F(z) = P(z) − z from z (kinsol_orbit.cpp). Returns true when it converged;
/// z is the last iterate; appends to the residual history and the evaluation count.
bool kinsol_fixed_point(PoincareMap& map, Vector& z, const OrbitOptions& options, PeriodicOrbit& orbit);
}  // namespace detail

PeriodicOrbit find_periodic_orbit(PoincareMap& map, const Vector& guess, const OrbitOptions& options) {
  options.validate();
  PeriodicOrbit orbit;
  map.set_reference(guess);
  Vector z = map.to_chart(guess);
  Vector x;
  try {
    x = map.from_chart(z);
  } catch (const std::runtime_error& e) {
    orbit.reason = std::string("the guess cannot be put on the section: ") + e.what();
    return orbit;
  }
  if (options.solver == NewtonSolver::kKinsol) {
    const bool ok = detail::kinsol_fixed_point(map, z, options, orbit);
    if (!ok) {
      orbit.state = map.from_chart(z);
      orbit.chart_state = z;
      return orbit;  // reason set by the solver
    }
    x = map.from_chart(z);
  }
  const int solver_iterations = orbit.iterations;
  for (int iter = 0; iter < options.max_iterations; ++iter) {
    MapJacobian j = jacobian(map, x, options.jacobian);
    orbit.map_evaluations += j.map_evaluations;
    if (!j.ok()) {
      orbit.reason = "the map has no value at iterate " + std::to_string(iter) + ": " +
                     std::string(to_string(j.failure)) + " — " + j.message;
      return orbit;
    }
    const Vector residual = map.to_chart(j.image) - z;
    const double norm = scaled_norm(residual, z);
    orbit.residual_history.push_back(norm);
    orbit.iterations = solver_iterations + iter;
    if (norm <= options.tolerance) {
      orbit.converged = true;
      {
        std::ostringstream msg;
        msg << "converged: |P(z) - z| = " << std::setprecision(3) << norm << " after " << iter
            << " iterations";
        orbit.reason = msg.str();
      }
      orbit.chart_drop = map.chart_drop();
      orbit.state = x;
      orbit.chart_state = z;
      orbit.period = j.return_time;
      orbit.monodromy = j.chart;
      orbit.full_monodromy = j.full;
      if (options.both_methods) {
        const JacobianMethod other = options.jacobian == JacobianMethod::kVariational
                                         ? JacobianMethod::kFiniteDifferences
                                         : JacobianMethod::kVariational;
        MapJacobian jo = jacobian(map, x, other);
        orbit.map_evaluations += jo.map_evaluations;
        if (jo.ok()) {
          orbit.monodromy_other = jo.chart;
          if (orbit.full_monodromy.size() == 0) orbit.full_monodromy = jo.full;
        }
      }
      orbit.floquet = floquet_analysis(orbit.monodromy, orbit.full_monodromy);
      map.set_reference(x, orbit.chart_drop);
      return orbit;
    }
    const Matrix a = j.chart - Matrix::Identity(z.size(), z.size());
    Eigen::FullPivLU<Matrix> lu(a);
    if (!lu.isInvertible()) {
      orbit.reason = "DP - I is singular at iterate " + std::to_string(iter) + " (a multiplier at +1: fold?)";
      return orbit;
    }
    const Vector dz = lu.solve(-residual);
    double lambda = 1.0;
    Vector z_new = z + dz;
    Vector x_new;
    bool accepted = false;
    for (int h = 0; h <= (options.line_search ? options.max_halvings : 0); ++h, lambda *= 0.5) {
      z_new = z + lambda * dz;
      try {
        x_new = map.from_chart(z_new);
      } catch (const std::runtime_error&) {
        continue;
      }
      if (!options.line_search) {
        accepted = true;
        break;
      }
      const PoincareReturn trial = map.evaluate(x_new);
      ++orbit.map_evaluations;
      if (trial.ok() && scaled_norm(map.to_chart(trial.state) - z_new, z_new) < norm) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      std::ostringstream msg;
      msg << "no decrease of |P(z) - z| along the Newton step at iterate " << iter << " (residual " << norm
          << "): the guess is too far from an orbit";
      orbit.reason = msg.str();
      orbit.state = x;
      orbit.chart_state = z;
      return orbit;
    }
    z = z_new;
    x = x_new;
  }
  orbit.reason = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
  orbit.state = x;
  orbit.chart_state = z;
  return orbit;
}

}  // namespace stride::analysis
