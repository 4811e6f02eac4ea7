#include "stride/models/slip/reference_gait.hpp"

#include <Eigen/QR>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace stride::models::slip {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

double FourierSeries::value(double x) const {
  const double w = kTwoPi / period;
  double s = mean;
  for (int k = 1; k <= harmonics(); ++k) {
    s += cos_coeffs[k - 1] * std::cos(k * w * x) + sin_coeffs[k - 1] * std::sin(k * w * x);
  }
  return s;
}

double FourierSeries::derivative(double x) const {
  const double w = kTwoPi / period;
  double s = 0.0;
  for (int k = 1; k <= harmonics(); ++k) {
    const double kw = k * w;
    s += kw * (-cos_coeffs[k - 1] * std::sin(kw * x) + sin_coeffs[k - 1] * std::cos(kw * x));
  }
  return s;
}

double FourierSeries::second_derivative(double x) const {
  const double w = kTwoPi / period;
  double s = 0.0;
  for (int k = 1; k <= harmonics(); ++k) {
    const double kw = k * w;
    s -= kw * kw * (cos_coeffs[k - 1] * std::cos(kw * x) + sin_coeffs[k - 1] * std::sin(kw * x));
  }
  return s;
}

void FourierSeries::validate() const {
  if (!(period > 0.0) || !std::isfinite(period)) {
    throw std::invalid_argument("FourierSeries: period must be positive, got " + std::to_string(period));
  }
  if (sin_coeffs.size() != cos_coeffs.size()) {
    throw std::invalid_argument("FourierSeries: sine coefficients: expected " +
                                std::to_string(cos_coeffs.size()) + ", got " +
                                std::to_string(sin_coeffs.size()));
  }
}

FourierSeries FourierSeries::fit(double period, int harmonics, const Vector& x, const Vector& s) {
  if (x.size() != s.size()) {
    throw std::invalid_argument("FourierSeries::fit: values: expected " + std::to_string(x.size()) +
                                ", got " + std::to_string(s.size()));
  }
  if (harmonics < 0) throw std::invalid_argument("FourierSeries::fit: harmonics must be >= 0");
  const int cols = 2 * harmonics + 1;
  if (x.size() < cols) {
    throw std::invalid_argument("FourierSeries::fit: samples: expected at least " + std::to_string(cols) +
                                ", got " + std::to_string(x.size()));
  }
  const double w = kTwoPi / period;
  Matrix a(x.size(), cols);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    a(i, 0) = 1.0;
    for (int k = 1; k <= harmonics; ++k) {
      a(i, 2 * k - 1) = std::cos(k * w * x[i]);
      a(i, 2 * k) = std::sin(k * w * x[i]);
    }
  }
  const Vector c = a.colPivHouseholderQr().solve(s);
  FourierSeries f;
  f.period = period;
  f.mean = c[0];
  f.cos_coeffs.resize(harmonics);
  f.sin_coeffs.resize(harmonics);
  for (int k = 1; k <= harmonics; ++k) {
    f.cos_coeffs[k - 1] = c[2 * k - 1];
    f.sin_coeffs[k - 1] = c[2 * k];
  }
  f.validate();
  return f;
}

ReferenceGait::ReferenceGait(FourierSeries height, FourierSeries speed, ReferenceGaitInfo info)
    : height_(std::move(height)), speed_(std::move(speed)), info_(std::move(info)) {
  height_.validate();
  speed_.validate();
  if (!(info_.step_length > 0.0)) throw std::invalid_argument("ReferenceGait: step_length must be positive");
  if (std::abs(height_.period - info_.step_length) > 1e-12 * info_.step_length ||
      std::abs(speed_.period - info_.step_length) > 1e-12 * info_.step_length) {
    throw std::invalid_argument("ReferenceGait: the series' periods must equal the step length");
  }
  if (!(info_.step_time > 0.0)) throw std::invalid_argument("ReferenceGait: step_time must be positive");
  if (info_.touchdown_state.size() != 0 && info_.touchdown_state.size() != 5) {
    throw std::invalid_argument("ReferenceGait: touchdown_state: expected 5, got " +
                                std::to_string(info_.touchdown_state.size()));
  }
}

void ReferenceGaitOptions::validate() const {
  search.validate();
  if (!(energy > 0.0) && !(target_speed > 0.0)) {
    throw std::invalid_argument("ReferenceGaitOptions: need a positive target_speed or energy");
  }
  if (harmonics < 1) throw std::invalid_argument("ReferenceGaitOptions: harmonics must be >= 1");
  if (samples < 2 * harmonics + 1) {
    throw std::invalid_argument("ReferenceGaitOptions: samples: expected at least " +
                                std::to_string(2 * harmonics + 1) + ", got " + std::to_string(samples));
  }
}

ReferenceGait make_reference_gait(const SlipParams& params, const PassiveGait& gait, int harmonics,
                                  int samples) {
  if (!gait.found) throw std::invalid_argument("make_reference_gait: the passive gait was not found");
  if (harmonics < 1 || samples < 2 * harmonics + 1) {
    throw std::invalid_argument("make_reference_gait: need harmonics >= 1 and samples >= 2 harmonics + 1");
  }
  hybrid::SimulatorOptions so = GaitSearchOptions::default_simulator();
  so.record_dense_output = true;
  hybrid::Simulator sim(make_passive_slip_with_midstance(params), so);
  const hybrid::SimulationResult r = sim.run(0, 0.0, gait.midstance_state, 10.0 * gait.step_time);
  const auto& ev = r.trajectory.events;
  if (ev.size() != 4 || ev[3].guard_name != "midstance") {
    throw std::runtime_error("make_reference_gait: the gait does not reproduce a step");
  }
  const double d = gait.step_length, t_lo = ev[2].time, period_t = ev[3].time;
  Vector xs(samples), hs(samples), vs(samples);
  for (int i = 0; i < samples; ++i) {
    const double t = period_t * i / samples;
    const Vector x = r.trajectory.sample(t);
    xs[i] = x[0] + (t >= t_lo ? d : 0.0);
    hs[i] = x[1];
    vs[i] = x[2] / params.hip_mass;
  }
  ReferenceGaitInfo info;
  info.step_length = d;
  info.phase_origin = gait.touchdown_state[0];
  info.step_time = gait.step_time;
  info.single_support_time = gait.single_support_time;
  info.energy = gait.energy;
  info.touchdown_state = Vector{{gait.touchdown_state[0], gait.touchdown_state[1], gait.touchdown_state[2],
                                 gait.touchdown_state[3], 0.0}};
  info.midstance_state = Vector{{0.0, gait.midstance_state[1], gait.midstance_state[2], 0.0, 0.0}};
  FourierSeries h = FourierSeries::fit(d, harmonics, xs, hs);
  FourierSeries v = FourierSeries::fit(d, harmonics, xs, vs);
  double hsq = 0.0, vsq = 0.0;
  for (int i = 0; i < samples; ++i) {
    const double eh = h.value(xs[i]) - hs[i], evv = v.value(xs[i]) - vs[i];
    hsq += eh * eh;
    vsq += evv * evv;
    info.height_fit_max = std::max(info.height_fit_max, std::abs(eh));
    info.speed_fit_max = std::max(info.speed_fit_max, std::abs(evv));
  }
  info.height_fit_rms = std::sqrt(hsq / samples);
  info.speed_fit_rms = std::sqrt(vsq / samples);
  return ReferenceGait(std::move(h), std::move(v), std::move(info));
}

ReferenceGait make_reference_gait(const SlipParams& params, const ReferenceGaitOptions& options) {
  options.validate();
  PassiveGait gait;
  if (options.energy > 0.0) {
    gait = find_passive_gait(params, options.energy, options.search);
  } else {
    const double lo = options.energy_lo > 0.0 ? options.energy_lo : 150.0;
    const double hi = options.energy_hi > 0.0 ? options.energy_hi : 154.0;
    gait = find_passive_gait_at_speed(params, options.target_speed, lo, hi, options.search);
  }
  if (!gait.found) throw std::runtime_error("make_reference_gait: " + gait.message);
  return make_reference_gait(params, gait, options.harmonics, options.samples);
}

}  // namespace stride::models::slip
