#include "stride/studies/study_options.hpp"

namespace stride::studies {
namespace {

using models::kInfinity;
using models::kPositive;
using models::ParameterSchema;

ParameterSchema<ToleranceOverride> tolerance_schema(const std::string& owner, const std::string& name,
                                                    const std::string& what) {
  return ParameterSchema<ToleranceOverride>(owner)
      .real(name + "_rtol", &ToleranceOverride::rtol, "",
            "relative tolerance of " + what + " (0: the scenario's)", 0.0, 0.5)
      .real(name + "_atol", &ToleranceOverride::atol, "",
            "absolute tolerance of " + what + " (0: rtol/10, or the scenario's when rtol is 0)", 0.0, 0.5);
}

}  // namespace

const ParameterSchema<HzdStudyOptions>& hzd_study_schema() {
  static const auto schema = [] {
    const std::string owner = "hzd";
    using O = HzdStudyOptions;
    return ParameterSchema<O>(owner)
        .count("basin_points", &O::basin_points, "", "L1⁻ values on the basin line", 3, 100001)
        .real("basin_lower", &O::basin_lower, "", "line starts at basin_lower · L1* (> basin_upper)",
              kPositive, 100.0)
        .real("basin_upper", &O::basin_upper, "", "line ends at basin_upper · L1*", kPositive, 100.0)
        .count("basin_steps", &O::basin_steps, "", "returns per basin sample at most", 1, 100000)
        .real("basin_tolerance", &O::basin_tolerance, "", "converged when |L1 − L1*| ≤ this · |L1*|",
              kPositive, 0.5)
        .count("basin_scan_points", &O::basin_scan_points, "",
               "scan samples per side before the basin edges are bisected", 1, 10000)
        .real("edge_tolerance", &O::edge_tolerance, "", "bisected basin edge bracket width relative to |L1*|",
              kPositive, 0.5)
        .real("orbit_newton_tolerance", &O::orbit_newton_tolerance, "", "Newton tolerance of the orbits",
              kPositive, 1.0)
        .count("threads", &O::threads, "",
               "worker threads of the basin line and the basin-edge scan (0: all cores)", 0, 1024)
        .include(&O::orbit_tolerances,
                 tolerance_schema(owner, "orbit",
                                  "the orbits, their monodromy, the gain sweep, the contact check"))
        .include(&O::basin_tolerances, tolerance_schema(owner, "basin", "the basin samples"));
  }();
  return schema;
}

// The SLSQP settings of a study that optimizes `objective` (a name for the docs).
static ParameterSchema<analysis::NlpOptions> nlp_schema(const std::string& owner,
                                                        const std::string& objective) {
  return ParameterSchema<analysis::NlpOptions>(owner)
      .count("max_evaluations", &analysis::NlpOptions::max_evaluations, "",
             "SLSQP model evaluations per solve at most", 1, 1000000)
      .real("ftol_rel", &analysis::NlpOptions::ftol_rel, "", "SLSQP relative change of " + objective, 0.0,
            1.0)
      .real("xtol_rel", &analysis::NlpOptions::xtol_rel, "", "SLSQP relative change of the parameters", 0.0,
            1.0)
      .real("constraint_tolerance", &analysis::NlpOptions::constraint_tolerance, "",
            "allowed violation of each constraint", 0.0, 1.0);
}

const ParameterSchema<BauerStudyOptions>& bauer_study_schema() {
  static const auto schema = [] {
    const std::string owner = "bauer2016";
    using O = BauerStudyOptions;
    const auto nlp = nlp_schema(owner, "c_T");
    const auto verify =
        ParameterSchema<HzdVerificationOptions>(owner)
            .flag("basin", &HzdVerificationOptions::basin, "full-model basin edges of every gait")
            .count("basin_steps", &HzdVerificationOptions::basin_steps, "",
                   "returns per basin sample at most", 1, 100000)
            .real("edge_tolerance", &HzdVerificationOptions::edge_tolerance, "",
                  "basin edges bisected to this · |L1*|", kPositive, 0.5);
    return ParameterSchema<O>(owner)
        .count("degree", &O::degree, "", "Bézier degree n_α (Bauer2016 Table 1: 21)", 3, 32)
        .count("n_theta", &O::n_theta, "", "samples of θ (Table 2: 401)", 3, 100001)
        .real("start_speed", &O::start_speed, "m/s", "the chain starts at the listed speed nearest this",
              kPositive, 10.0)
        .flag("cross_starts", &O::cross_starts, "re-solve every speed from the other robot's optimum")
        .flag("verify", &O::verify, "verify every optimized gait on the full model")
        .count("max_speed_halvings", &O::max_speed_halvings, "",
               "retry a failed warm start through intermediate speeds (halvings)", 0, 6)
        .real("gain_omega", &O::gain_omega, "rad/s", "PD gain ω of the verification, at least", kPositive,
              1000.0)
        .real("gain_periods", &O::gain_periods, "", "... and at least gain_periods / T (0: gain_omega only)",
              0.0, 100.0)
        .count("slice_resolution", &O::slice_resolution, "",
               "basin slices L1⁻ × swing-hip rate at 0.3, 1.3, 2.3 m/s: odd points per axis (0: none)", 0,
               101)
        .real("slice_offset", &O::slice_offset, "rad/s", "basin slices: swing-hip velocity offsets ± this",
              kPositive, 100.0)
        .count("threads", &O::threads, "", "worker threads (0: all cores)", 0, 1024)
        .include(&O::nlp, nlp)
        .include(&O::verification, verify);
  }();
  return schema;
}

const ParameterSchema<BauerStructureStudyOptions>& bauer_structure_study_schema() {
  static const auto schema = [] {
    const std::string owner = "bauer2016_structure";
    using O = BauerStructureStudyOptions;
    return ParameterSchema<O>(owner)
        .count("degree", &O::degree, "", "Bézier degree n_α of this run's re-evaluation (Table 1: 21)", 3, 32)
        .count("n_theta", &O::n_theta, "", "samples of θ of this run's re-evaluation (Table 2: 401)", 3,
               100001)
        .flag("paper_beta", &O::paper_beta, "also evaluate Table 3's β in our inner loop")
        .flag("combination", &O::combination, "the Sec. 4.2 combination check (ls_ls + lt1_ls2 + lt_lt)")
        .count("threads", &O::threads, "", "worker threads (0: all cores)", 0, 1024)
        .include(&O::nlp, nlp_schema(owner, "c_T"));
  }();
  return schema;
}

const ParameterSchema<FarrellStudyOptions>& farrell_study_schema() {
  static const auto schema = [] {
    const std::string owner = "farrell";
    using O = FarrellStudyOptions;
    const auto nlp = nlp_schema(owner, "C_w");
    return ParameterSchema<O>(owner)
        .real("speed", &O::speed, "m/s", "average speed of Tables II-III (Farrell: 1.25)", kPositive, 10.0)
        .count("n_samples", &O::n_samples, "", "samples of s per step", 11, 100001)
        .count("objective", &O::objective, "",
               "0: C_w of eq. (31) as printed; 1: sum of |joint powers|; 2: integral of torque squared", 0, 2)
        .flag("case1_grid", &O::case1_grid, "Case 1 on K in {25, 50, 75} x q0 in {3.2, 3.3, 3.4}")
        .flag("verify", &O::verify, "verify every gait on the full 12-state closed loop")
        .real("standing_calibration", &O::standing_calibration, "J/s",
              "no-spring standing cost that calibrates V_m/K_t (Table II: 563)", kPositive, kInfinity)
        .include(&O::nlp, nlp);
  }();
  return schema;
}

const ParameterSchema<VisserOptions>& visser_study_schema() {
  static const auto schema = [] {
    const std::string owner = "visser";
    using O = VisserOptions;
    return ParameterSchema<O>(owner)
        .real("family_energy_lo", &O::family_energy_lo, "J", "passive gait family from", kPositive, kInfinity)
        .real("family_energy_hi", &O::family_energy_hi, "J", "passive gait family to", kPositive, kInfinity)
        .count("family_points", &O::family_points, "", "gaits of the family", 2, 200)
        .count("boundary_iterations", &O::boundary_iterations, "",
               "bisection halvings of the stability boundary", 0, 40)
        .count("cot_steps", &O::cot_steps, "", "steps of the speed / cost-of-transport walks", 1, 1000)
        .count("compare_harmonics", &O::compare_harmonics, "", "harmonics of the coarser reference fit", 1,
               64)
        .count("figure_steps", &O::figure_steps, "", "V-SLIP steps from the scenario's start (figures)", 1,
               1000)
        .count("figure_samples", &O::figure_samples, "", "figure samples per step", 10, 5000)
        .count("passive_steps", &O::passive_steps, "", "steps of the passive energy-conservation run", 1,
               1000)
        .count("terrain_steps", &O::terrain_steps, "", "steps over the single step in the ground", 4, 1000)
        .real("terrain_tolerance", &O::terrain_tolerance, "m", "V-SLIP recovered when max |h1| < this",
              kPositive, 1.0)
        .real("swing_terrain_tolerance", &O::swing_terrain_tolerance, "",
              "swing models: lift-off deviation [m, m/s]", kPositive, 1.0)
        .count("basin_resolution", &O::basin_resolution, "", "mid-stance basin grid per axis", 2, 101)
        .real("basin_height_lo", &O::basin_height_lo, "m", "mid-stance basin: hip height from", kPositive,
              kInfinity)
        .real("basin_height_hi", &O::basin_height_hi, "m", "mid-stance basin: hip height to", kPositive,
              kInfinity)
        .real("basin_speed_lo", &O::basin_speed_lo, "m/s", "mid-stance basin: forward speed from", kPositive,
              kInfinity)
        .real("basin_speed_hi", &O::basin_speed_hi, "m/s", "mid-stance basin: forward speed to", kPositive,
              kInfinity)
        .count("basin_steps_passive", &O::basin_steps_passive, "", "returns per passive basin sample", 1,
               1000)
        .count("basin_steps", &O::basin_steps, "", "returns per V-SLIP / swing basin sample", 1, 1000)
        .real("basin_tolerance", &O::basin_tolerance, "", "converged within this of the orbit (chart)",
              kPositive, 1.0)
        .count("swing_basin_resolution", &O::swing_basin_resolution, "", "lift-off basin grid per axis", 2,
               101)
        .real("swing_basin_height", &O::swing_basin_height, "m", "lift-off basin: ± hip height", kPositive,
              1.0)
        .real("swing_basin_speed_lo", &O::swing_basin_speed_lo, "", "lift-off basin: speed factor from",
              kPositive, 10.0)
        .real("swing_basin_speed_hi", &O::swing_basin_speed_hi, "", "lift-off basin: speed factor to",
              kPositive, 10.0)
        .count("swing_basin_steps", &O::swing_basin_steps, "", "returns per lift-off basin sample", 1, 1000)
        .count("threads", &O::threads, "", "basin worker threads (0: all cores)", 0, 1024)
        .include(
            &O::gait_tolerances,
            tolerance_schema(owner, "gait", "the passive gaits (family, multipliers, energy conservation)"))
        .include(&O::basin_passive_tolerances, tolerance_schema(owner, "basin_passive", "the passive basin"))
        .include(&O::basin_tolerances, tolerance_schema(owner, "basin", "the V-SLIP basin"))
        .include(&O::swing_basin_tolerances, tolerance_schema(owner, "swing_basin", "the lift-off basin"));
  }();
  return schema;
}

}  // namespace stride::studies
