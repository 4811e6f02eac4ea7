#include "stride/models/slip/reference_gait.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace stride::models::slip {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

namespace {
/// Σ_k (a_k cos kθ + b_k sin kθ) weighted by 1, kω and (kω)² (the value and the first two
/// derivatives, before the signs and the mean), θ = ωx, by the angle-addition recurrence from one
/// sin/cos (the callers that need one sum let the compiler drop the others).
struct FourierSums {
  double c0 = 0.0;  // Σ a_k cos + b_k sin
  double s1 = 0.0;  // Σ kω (b_k cos − a_k sin)
  double c2 = 0.0;  // Σ (kω)² (a_k cos + b_k sin)
};

FourierSums fourier_sums(const Vector& a, const Vector& b, double w, double x) {
  FourierSums r;
  const double theta = w * x;
  const double c1 = std::cos(theta), s1 = std::sin(theta);
  double ck = c1, sk = s1;
  const Eigen::Index n = a.size();
  for (Eigen::Index k = 0; k < n; ++k) {
    const double kw = static_cast<double>(k + 1) * w;
    const double even = a[k] * ck + b[k] * sk;
    r.c0 += even;
    r.s1 += kw * (b[k] * ck - a[k] * sk);
    r.c2 += kw * kw * even;
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
  }
  return r;
}
}  // namespace

double FourierSeries::value(double x) const {
  return mean + fourier_sums(cos_coeffs, sin_coeffs, kTwoPi / period, x).c0;
}

double FourierSeries::derivative(double x) const {
  return fourier_sums(cos_coeffs, sin_coeffs, kTwoPi / period, x).s1;
}

double FourierSeries::second_derivative(double x) const {
  return -fourier_sums(cos_coeffs, sin_coeffs, kTwoPi / period, x).c2;
}

FourierSample FourierSeries::evaluate(double x) const {
  const FourierSums r = fourier_sums(cos_coeffs, sin_coeffs, kTwoPi / period, x);
  return {mean + r.c0, r.s1, -r.c2};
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

ReferenceGaitSample ReferenceGait::sample(double q1) const {
  // Both series have the period D (checked by the constructor): one sin/cos of ωq1 and one
  // recurrence up to the larger number of harmonics.
  const double w = kTwoPi / height_.period;
  const double c1 = std::cos(w * q1), s1 = std::sin(w * q1);
  const Eigen::Index nh = height_.cos_coeffs.size(), ns = speed_.cos_coeffs.size();
  const Eigen::Index n = std::max(nh, ns);
  double h0 = 0.0, h1 = 0.0, h2 = 0.0, v0 = 0.0, v1 = 0.0;
  double ck = c1, sk = s1;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double kw = static_cast<double>(k + 1) * w;
    if (k < nh) {
      const double a = height_.cos_coeffs[k], b = height_.sin_coeffs[k];
      const double even = a * ck + b * sk;
      h0 += even;
      h1 += kw * (b * ck - a * sk);
      h2 += kw * kw * even;
    }
    if (k < ns) {
      const double a = speed_.cos_coeffs[k], b = speed_.sin_coeffs[k];
      v0 += a * ck + b * sk;
      v1 += kw * (b * ck - a * sk);
    }
    const double cn = ck * c1 - sk * s1;
    sk = sk * c1 + ck * s1;
    ck = cn;
  }
  return {height_.mean + h0, h1, -h2, speed_.mean + v0, v1};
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
