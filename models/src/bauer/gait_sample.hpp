#pragma once
// Internal: the physics of one sample of the zero-dynamics manifold (gait_problem.hpp, "Method"),
// written once for any scalar S (double, or hybrid::Dual seeded on the 13 sample inputs).

#include <Eigen/Core>
#include <array>

#include "stride/models/multibody/five_link_biped.hpp"
#include "stride/models/multibody/planar_tree.hpp"

namespace stride::models::bauer::detail {

/// z = (h_r (4), θ, h_r' (4), h_r'' (4)) of one sample.
inline constexpr int kSampleInputs = 13;

/// Outputs of sample_physics, in this order.
enum SampleOutput : int {
  kFTheta = 0,  // f_θ = 1/(M λ)_5 = θ̇/L1, Bauer2016 eq. (53)
  kFL1 = 1,     // f_L1 = −m g x_com, eq. (53)
  kU0 = 2,      // u = u2 θ̇² + u0 (4 each), eq. (5) on the manifold, no passive forces
  kU2 = 6,
  kF0 = 10,  // F1 = F2 θ̇² + F0 (2 each), ground on robot
  kF2 = 12,
  kSwingX = 14,  // r2 (swing foot from the stance foot)
  kSwingY = 15,
  kComVx = 16,  // ṙ_com per unit θ̇ (2)
  kComVy = 17,
  kSwingVy = 18,  // ṙ2y per unit θ̇
  kKinetic = 19,  // E_kin per unit θ̇²: ½ λᵀ M λ
  kSampleOutputs = 20,
};

template <class S>
using SampleArray = std::array<S, kSampleOutputs>;

/// The sample physics of the pinned 5-link biped through its augmented (floating) tree: with the
/// foot at rest, the tree rows of M_a, c_a, G_a are the stance model's and the two foot rows give
/// the contact force (five_link_biped.hpp). `t`, `o`: q_tree = T q_B + o.
template <class S>
SampleArray<S> sample_physics(const multibody::PlanarTree& augmented, const Eigen::Matrix<double, 5, 5>& t,
                              const Eigen::Matrix<double, 5, 1>& o, double shank_length,
                              const std::array<S, kSampleInputs>& z) {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using Vec5 = Eigen::Matrix<S, 5, 1>;
  // Bauer2016 eqs. (8), (40): q5 = θ − q1 − q3/2, λ = dq/dθ, λ' = d²q/dθ².
  Vec5 qb, lb, lpb;
  for (int r = 0; r < 4; ++r) {
    qb(r) = z[r];
    lb(r) = z[5 + r];
    lpb(r) = z[9 + r];
  }
  qb(4) = z[4] - z[0] - 0.5 * z[2];
  lb(4) = 1.0 - z[5] - 0.5 * z[7];
  lpb(4) = -z[9] - 0.5 * z[11];
  const Eigen::Matrix<S, 5, 5> ts = t.template cast<S>();
  Vec qa = Vec::Zero(7), la = Vec::Zero(7), lpa = Vec::Zero(7);
  qa.tail(5) = ts * qb + o.template cast<S>();
  la.tail(5) = ts * lb;
  lpa.tail(5) = ts * lpb;

  const auto ma = augmented.mass_matrix<S>(qa);
  const Vec ca = augmented.coriolis<S>(qa, la);  // c(q, λ): the θ̇² coefficient of c(q, λ θ̇)
  const Vec ga = augmented.gravity<S>(qa);

  const Vec ml = ma.bottomRightCorner(5, 5) * la.tail(5);
  const Vec mlp = ma.bottomRightCorner(5, 5) * lpa.tail(5);
  const Vec5 pb = ts.transpose() * ml;                  // M_B λ
  const Vec5 qq = ts.transpose() * (mlp + ca.tail(5));  // M_B λ' + c_B(q, λ)
  const Vec5 gb = ts.transpose() * ga.tail(5);          // G_B
  // The unactuated row (q5) of M_B q̈ + c_B + G_B = [u; 0] with q̈ = λ θ̈ + λ' θ̇²: θ̈ = a θ̇² + b.
  const S a = -qq(4) / pb(4);
  const S b = -gb(4) / pb(4);

  SampleArray<S> out;
  out[kFTheta] = 1.0 / pb(4);  // (M_B λ)_5 = ∂T/∂q̇5 per unit θ̇ = L1/θ̇ (q5 absolute)
  out[kFL1] = -gb(4);          // ∂V/∂q5 = m g x_com
  for (int r = 0; r < 4; ++r) {
    out[kU2 + r] = pb(r) * a + qq(r);
    out[kU0 + r] = pb(r) * b + gb(r);
  }
  // Foot rows: F1 = [M_a q̈_a + c_a + G_a]_{x,y}.
  const Vec acc2 = la * a + lpa;
  const Vec acc0 = la * b;
  for (int r = 0; r < 2; ++r) {
    out[kF2 + r] = ma.row(r).dot(acc2) + ca(r);
    out[kF0 + r] = ma.row(r).dot(acc0) + ga(r);
  }
  const Eigen::Vector2d foot(shank_length, 0.0);
  const auto swing = augmented.point_position<S>(qa, multibody::kSwingShank, foot);
  out[kSwingX] = swing(0);
  out[kSwingY] = swing(1);
  const auto jc = augmented.com_jacobian<S>(qa);
  const auto j2 = augmented.point_jacobian<S>(qa, multibody::kSwingShank, foot);
  out[kComVx] = jc.row(0).dot(la);
  out[kComVy] = jc.row(1).dot(la);
  out[kSwingVy] = j2.row(1).dot(la);
  out[kKinetic] = 0.5 * la.tail(5).dot(ml);
  return out;
}

}  // namespace stride::models::bauer::detail
