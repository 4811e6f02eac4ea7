// The registry entries "slip.passive" and "slip.vslip" (issue #4): defaults are Visser et al.
// Table I, the start is the chosen gait's mid-stance state (perturbed as asked), and misuse
// throws.

#include "stride/models/slip/slip_registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "stride/hybrid/simulator.hpp"
#include "stride/models/slip/vslip.hpp"

namespace slip = stride::models::slip;
namespace models = stride::models;
namespace hy = stride::hybrid;

// Table I of Visser et al. as the registry's defaults.
TEST(SlipRegistry, DefaultsAreTableI) {
  const auto& v = models::find_model("slip.vslip").defaults;
  EXPECT_EQ(v.at("hip_mass"), 15.0);
  EXPECT_EQ(v.at("rest_length"), 1.0);
  EXPECT_EQ(v.at("transition_margin"), 0.01);
  EXPECT_NEAR(v.at("attack_angle"), 62.5 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_EQ(v.at("stiffness"), 2000.0);
  EXPECT_EQ(v.at("stiffness_min"), 0.0);
  EXPECT_EQ(v.at("stiffness_max"), 10000.0);
  EXPECT_EQ(v.at("kappa_p"), 350.0);
  EXPECT_EQ(v.at("kappa_d"), 40.0);
  EXPECT_EQ(v.at("kappa_v"), 15.0);
  EXPECT_EQ(v.at("target_speed"), 1.18);  // Sec. VI
  EXPECT_EQ(v.at("harmonics"), 16.0);     // footnote 1, our N
  const auto& p = models::find_model("slip.passive").defaults;
  EXPECT_EQ(p.at("stiffness"), 2000.0);
  EXPECT_FALSE(p.contains("kappa_p"));  // the passive model has no controller
}

// slip.passive at a given energy starts at the gait's mid-stance (ξ = 0, p2 = 0) with H = E
// (eq. (4)); start_height and start_momentum move the start as documented; a run of one second
// conserves H to 1e-9 relative (no ports, no impacts).
TEST(SlipRegistry, PassiveStartsOnItsGait) {
  const double e = 152.0;
  const models::ModelInstance m = models::make_model("slip.passive", {{"energy", e}});
  ASSERT_EQ(m.initial_state.size(), 4);
  EXPECT_EQ(m.initial_mode, slip::kSingleSupport);
  EXPECT_EQ(m.initial_state[0], 0.0);
  EXPECT_EQ(m.initial_state[3], 0.0);
  const slip::SlipParams p;
  EXPECT_NEAR(slip::passive_slip_energy(p, m.initial_state), e, 1e-9 * e);
  const models::ModelInstance q =
      models::make_model("slip.passive", {{"energy", e}, {"start_height", -0.01}, {"start_momentum", 1.1}});
  EXPECT_NEAR(q.initial_state[1], m.initial_state[1] - 0.01, 1e-15);
  EXPECT_NEAR(q.initial_state[2], 1.1 * m.initial_state[2], 1e-12);
  hy::SimulatorOptions so;
  so.rtol = 1e-11;
  so.atol = 1e-12;
  hy::Simulator sim(m.system, so);
  const hy::SimulationResult r = sim.run(m.initial_mode, 0.0, m.initial_state, 1.0);
  ASSERT_EQ(r.status.reason, hy::StopReason::kEndTime) << r.status.message;
  EXPECT_GE(r.trajectory.events.size(), 2u);  // touchdown and lift-off at least
  EXPECT_NEAR(slip::passive_slip_energy(p, r.final_state), e, 1e-9 * e);
}

// slip.vslip (default: the 1.18 m/s gait) starts at the reference's mid-stance state with zero
// audit states; its speed there is the passive gait's (the start lies on the passive orbit).
TEST(SlipRegistry, VslipStartsAtTheReferenceMidstance) {
  const models::ModelInstance m = models::make_model("slip.vslip");
  ASSERT_EQ(m.initial_state.size(), 7);
  EXPECT_EQ(m.state_names.size(), 7u);
  EXPECT_EQ(m.initial_mode, "single");
  const slip::SlipParams p;
  const auto ref = slip::slip_reference_from(p, models::find_model("slip.vslip").defaults);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(m.initial_state[i], ref->midstance_state()[i], 1e-12) << i;
  EXPECT_EQ(m.initial_state[5], 0.0);
  EXPECT_EQ(m.initial_state[6], 0.0);
  // at mid-stance the reference height is the passive gait's, to the fit error
  EXPECT_NEAR(ref->height(0.0), m.initial_state[1], 10 * ref->info().height_fit_max + 1e-12);
}

TEST(SlipRegistry, MisuseThrows) {
  EXPECT_THROW(models::make_model("slip.vslip", {{"harmonics", 2.5}}), std::invalid_argument);
  EXPECT_THROW(models::make_model("slip.vslip", {{"harmonics", 0}}), std::invalid_argument);
  EXPECT_THROW(models::make_model("slip.passive", {{"start_momentum", 0.0}}), std::invalid_argument);
  EXPECT_THROW(models::make_model("slip.passive", {{"hip_mass", -1.0}}), std::invalid_argument);
  // far beyond the end of the family (measured: none above ~157.5 J)
  EXPECT_THROW(models::make_model("slip.passive", {{"energy", 200.0}}), std::invalid_argument);
  EXPECT_THROW(models::make_model("slip.passive", {{"kappa_p", 1.0}}),
               std::invalid_argument);  // no such parameter
}

// slip.feet / slip.knees start just after a lift-off of the reference (the swing-leg models'
// lift-off maps applied to reference_lift_off_state), perturbed as documented, with zero audit
// states; the defaults carry Sec. IV-C / V-C's parameters.
TEST(SlipRegistry, SwingLegModelsStartAfterALiftOff) {
  const auto& fd = models::find_model("slip.feet").defaults;
  EXPECT_EQ(fd.at("foot_mass"), 2.5);
  EXPECT_EQ(fd.at("kappa_a"), 1000.0);
  EXPECT_EQ(fd.at("kappa_w"), 40.0);
  const auto& kd = models::find_model("slip.knees").defaults;
  EXPECT_EQ(kd.at("kappa_l"), 1000.0);
  EXPECT_EQ(kd.at("kappa_n"), 40.0);
  EXPECT_EQ(kd.at("retraction"), 0.075);

  const slip::VslipFeetParams fp = slip::slip_feet_params_from(fd);
  const slip::HipReference ref = slip::hip_reference(*slip::slip_reference_from(fp, fd));
  const Eigen::VectorXd lo =
      slip::feet_lift_off_map(fp, ref.step_length, slip::reference_lift_off_state(fp, ref));
  const models::ModelInstance f =
      models::make_model("slip.feet", {{"start_height", 0.01}, {"start_momentum", 0.9}});
  ASSERT_EQ(f.initial_state.size(), slip::kFeetSingleSupportDim + slip::kAuditStates);
  EXPECT_EQ(f.state_names.size(), static_cast<std::size_t>(f.initial_state.size()));
  EXPECT_EQ(f.initial_mode, "single_support");
  EXPECT_NEAR(f.initial_state[0], lo[0], 1e-12);
  EXPECT_NEAR(f.initial_state[1], lo[1] + 0.01, 1e-12);
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(f.initial_state[i], 0.9 * lo[i], 1e-12) << i;
  for (int i = 6; i < slip::kFeetSingleSupportDim; ++i) EXPECT_EQ(f.initial_state[i], lo[i]) << i;
  EXPECT_EQ(f.initial_state.tail(slip::kAuditStates).cwiseAbs().maxCoeff(), 0.0);

  const models::ModelInstance k = models::make_model("slip.knees");
  ASSERT_EQ(k.initial_state.size(), slip::kKneesSingleSupportDim + slip::kAuditStates);
  EXPECT_EQ(k.state_names.size(), static_cast<std::size_t>(k.initial_state.size()));
  const slip::VslipKneesParams kp = slip::slip_knees_params_from(kd);
  const Eigen::VectorXd klo =
      slip::knees_lift_off_map(kp, ref.step_length, slip::reference_lift_off_state(kp.base, ref));
  EXPECT_LT((k.initial_state.head(slip::kKneesSingleSupportDim) - klo).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(models::make_model("slip.knees", {{"retraction", 1.5}}), std::invalid_argument);
  EXPECT_THROW(models::make_model("slip.feet", {{"foot_mass", -1.0}}), std::invalid_argument);
}
