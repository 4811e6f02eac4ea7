#pragma once
/// \file vslip_feet_peer_input.hpp
/// The input of the Python peer bench/peers/vslip_feet_peer.py (JSON, nlohmann::json): the
/// parameters, the reference gait's Fourier series (height and speed), step length and T_swing,
/// and the start states of the peer's two modes. Used by bench_vslip_feet --export-peer and by the
/// peer test in tests/models/slip/vslip_feet_test.cpp (header-only, so that the test does not
/// depend on the bench programs being built).
///
/// Layout (the keys vslip_feet_peer.py reads):
///   {"params":    {hip_mass, rest_length, transition_margin, attack_angle, stiffness,
///                  stiffness_min, stiffness_max, kappa_p, kappa_d, kappa_v, gravity, foot_mass,
///                  kappa_a, kappa_w},
///    "reference": {"step_length", "single_support_time",
///                  "height": {"period", "mean", "cos": [...], "sin": [...]},
///                  "speed":  {"period", "mean", "cos": [...], "sin": [...]}},
///    "state":         [9 single-support entries, just after a lift-off]    (--mode step)
///    "section_state": [6 double-support entries, just before a lift-off]  (--mode poincare)}
/// Numbers are JSON doubles as nlohmann::json dumps them (shortest round-trip form), so a reader
/// that rounds correctly (Python's json, nlohmann) gets back the same doubles bit for bit.

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "stride/models/slip/reference_gait.hpp"
#include "stride/models/slip/vslip_feet.hpp"

namespace stride::bench {

namespace vslip_feet_peer_detail {

inline double finite(double v, const char* what) {
  if (!std::isfinite(v))
    throw std::invalid_argument(std::string("vslip_feet_peer_input: ") + what + " is not finite");
  return v;
}

inline nlohmann::ordered_json array(const Eigen::VectorXd& v, const char* what) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(finite(v[i], what));
  return a;
}

inline nlohmann::ordered_json series(const models::slip::FourierSeries& f, const char* what) {
  nlohmann::ordered_json s;
  s["period"] = finite(f.period, what);
  s["mean"] = finite(f.mean, what);
  s["cos"] = array(f.cos_coeffs, what);
  s["sin"] = array(f.sin_coeffs, what);
  return s;
}

inline void check_size(const char* what, Eigen::Index size, int expected) {
  if (size != expected)
    throw std::invalid_argument(std::string("vslip_feet_peer_input: ") + what + ": expected " +
                                std::to_string(expected) + " entries, got " + std::to_string(size));
}

}  // namespace vslip_feet_peer_detail

/// The peer's input (layout above; an ordered_json, so that callers can append their own keys and
/// the file keeps this order). `state`: single support just after a lift-off (9 entries, for
/// --mode step); `section_state`: double support just before a lift-off (6 entries, for --mode
/// poincare). \throws std::invalid_argument if a state has the wrong size or a number is not
/// finite (JSON has no NaN or infinity).
inline nlohmann::ordered_json vslip_feet_peer_input(const models::slip::VslipFeetParams& p,
                                                    const models::slip::ReferenceGait& gait,
                                                    const Eigen::VectorXd& state,
                                                    const Eigen::VectorXd& section_state) {
  namespace d = vslip_feet_peer_detail;
  d::check_size("state", state.size(), models::slip::kFeetSingleSupportDim);
  d::check_size("section_state", section_state.size(), models::slip::kDoubleSupportDim);
  nlohmann::ordered_json params;
  const auto put = [&](const char* key, double v) { params[key] = d::finite(v, key); };
  put("hip_mass", p.hip_mass);
  put("rest_length", p.rest_length);
  put("transition_margin", p.transition_margin);
  put("attack_angle", p.attack_angle);
  put("stiffness", p.stiffness);
  put("stiffness_min", p.stiffness_min);
  put("stiffness_max", p.stiffness_max);
  put("kappa_p", p.kappa_p);
  put("kappa_d", p.kappa_d);
  put("kappa_v", p.kappa_v);
  put("gravity", p.gravity);
  put("foot_mass", p.foot_mass);
  put("kappa_a", p.kappa_a);
  put("kappa_w", p.kappa_w);
  nlohmann::ordered_json reference;
  reference["step_length"] = d::finite(gait.step_length(), "step_length");
  reference["single_support_time"] = d::finite(gait.single_support_time(), "single_support_time");
  reference["height"] = d::series(gait.height_series(), "height series");
  reference["speed"] = d::series(gait.speed_series(), "speed series");
  nlohmann::ordered_json j;
  j["params"] = std::move(params);
  j["reference"] = std::move(reference);
  j["state"] = d::array(state, "state");
  j["section_state"] = d::array(section_state, "section_state");
  return j;
}

}  // namespace stride::bench
