// The sample physics of the Bauer gait problem (internal gait_sample.hpp) in the two AD scalars it
// may run in: Eigen's fixed-size AutoDiffScalar (what the problem uses) against Stride's
// hybrid::Dual (the library's reference AD scalar), values and all 13 × 20 derivatives.
#include "../../../models/src/bauer/gait_sample.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "stride/hybrid/dual.hpp"

namespace {

using namespace stride::models;
using bauer::detail::kSampleInputs;
using bauer::detail::kSampleOutputs;

TEST(BauerGaitSample, FixedSizeAdMatchesDual) {
  using Fixed = Eigen::AutoDiffScalar<Eigen::Matrix<double, kSampleInputs, 1>>;
  const multibody::FiveLinkBiped b;
  const double z0[kSampleInputs] = {0.1, -0.2, -0.3, -0.25, 0.12, 0.4, -0.6, 0.2, 0.3, 1.5, -0.7, 0.9, 0.2};
  std::array<Fixed, kSampleInputs> zf;
  std::array<stride::hybrid::Dual, kSampleInputs> zd;
  for (int k = 0; k < kSampleInputs; ++k) {
    zf[k] = Fixed(z0[k], kSampleInputs, k);
    zd[k] = stride::hybrid::Dual(z0[k], kSampleInputs, k);
  }
  const auto t = multibody::FiveLinkBiped::bauer_to_tree_matrix();
  const auto o = multibody::FiveLinkBiped::bauer_to_tree_offset();
  const auto of = bauer::detail::sample_physics<Fixed>(b.augmented(), t, o, b.params().shank_length, zf);
  const auto od =
      bauer::detail::sample_physics<stride::hybrid::Dual>(b.augmented(), t, o, b.params().shank_length, zd);
  for (int k = 0; k < kSampleOutputs; ++k) {
    const double scale = 1.0 + std::abs(od[k].value()) + od[k].derivatives().cwiseAbs().maxCoeff();
    EXPECT_NEAR(of[k].value(), od[k].value(), 1e-13 * scale) << k;
    EXPECT_LT((of[k].derivatives() - od[k].derivatives()).cwiseAbs().maxCoeff(), 1e-12 * scale) << k;
  }
}

}  // namespace
