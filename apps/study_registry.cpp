// The [study] entries of `stride report`: each reads its options from the scenario (the schema
// in Stride::studies), calls the study and renders its result.
#include <chrono>

#include "stride/models/slip/slip_registry.hpp"
#include "stride/studies/study_options.hpp"
#include "stride/studies/text.hpp"
#include "structure_result.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

template <class Options>
StudyInfo describe(std::string name, std::string description, std::string model_list,
                   std::function<bool(std::string_view)> accepts,
                   const models::ParameterSchema<Options>& schema) {
  StudyInfo info;
  info.name = std::move(name);
  info.description = std::move(description);
  info.models = std::move(model_list);
  info.accepts = std::move(accepts);
  info.defaults = schema.defaults();
  info.fields = schema.fields();
  info.validate = [&schema](const models::ParameterSet& o) { schema.read(o).validate_settings(); };
  return info;
}

std::string seconds_since(std::chrono::steady_clock::time_point start) {
  return studies::format_rounded(
             std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 3) +
         " s";
}

/// The run of the scenario, when it completed without a failure (studies check it).
const hybrid::SimulationResult* usable_run(const RunRecord& run) {
  return run.completed && !run.failed() ? &run.result : nullptr;
}

}  // namespace

StudyInfo hzd_study_info() {
  StudyInfo info = describe(
      "hzd", "HZD cross-check: closed-form hybrid zero dynamics against the full closed loop",
      "hzd.bauer, hzd.rabbit",
      [](std::string_view model) { return model == "hzd.bauer" || model == "hzd.rabbit"; },
      studies::hzd_study_schema());
  info.run = [](const StudyContext& ctx, const models::ParameterSet& values) {
    const auto start = std::chrono::steady_clock::now();
    const Scenario& sc = ctx.run.scenario;
    studies::HzdStudyOptions o = studies::hzd_study_schema().read(values);
    o.scenario = sc.name;
    o.robot = sc.model.substr(sc.model.find('.') + 1);
    o.model = models::hzd::make_walker_model(o.robot, sc.parameters);
    o.omega = sc.parameters.at("omega");
    o.zeta = sc.parameters.at("zeta");
    o.solver = sc.options;
    o.run = usable_run(ctx.run);
    o.run_sample_dt = sc.sample_dt;
    StudyOutput out = render_hzd_study(ctx, o, studies::run_hzd_study(o));
    out.summary += ", " + seconds_since(start);
    return out;
  };
  return info;
}

StudyInfo bauer_study_info() {
  StudyInfo info = describe(
      "bauer2016",
      "Bauer2016 reproduction: optimal HZD gaits from 0.3 to 2.3 m/s without and with the ls_ls coupling, "
      "energies, stability and basins verified on the full model",
      "hzd.bauer", [](std::string_view model) { return model == "hzd.bauer"; },
      studies::bauer_study_schema());
  info.run = [](const StudyContext& ctx, const models::ParameterSet& values) {
    const auto start = std::chrono::steady_clock::now();
    const Scenario& sc = ctx.run.scenario;
    studies::BauerStudyOptions o = studies::bauer_study_schema().read(values);
    o.scenario = sc.name;
    o.verification.solver = sc.options;
    StudyOutput out = render_bauer_study(ctx, o, studies::run_bauer_study(o));
    out.summary += ", " + seconds_since(start);
    return out;
  };
  return info;
}

StudyInfo bauer_structure_study_info() {
  StudyInfo info = describe(
      "bauer2016_structure",
      "Bauer2016 structure: every coupling topology of Table 3 at the beta of the committed structure search "
      "(results/bauer_structure.json) and at the paper's beta, joint damping (Sec. 4.3)",
      "hzd.bauer", [](std::string_view model) { return model == "hzd.bauer"; },
      studies::bauer_structure_study_schema());
  info.run = [](const StudyContext& ctx, const models::ParameterSet& values) {
    const auto start = std::chrono::steady_clock::now();
    const Scenario& sc = ctx.run.scenario;
    studies::BauerStructureStudyOptions o = studies::bauer_structure_study_schema().read(values);
    o.scenario = sc.name;
    // The committed result of `stride bauer-structure`, beside the scenario file.
    const std::filesystem::path file = sc.path.parent_path() / "results" / "bauer_structure.json";
    o.record = read_structure_result(file);
    o.record_path = "scenarios/results/bauer_structure.json";
    StudyOutput out = render_bauer_structure_study(ctx, o, studies::run_bauer_structure_study(o));
    out.summary += ", " + seconds_since(start);
    return out;
  };
  return info;
}

StudyInfo farrell_study_info() {
  StudyInfo info = describe(
      "farrell",
      "Farrell reproduction: RABBIT with ankle springs under time-scaling control at 1.25 m/s, optimal "
      "motions and springs (Tables II-III), costs of walking and standing, verified on the full model",
      "rabbit.farrell", [](std::string_view model) { return model == "rabbit.farrell"; },
      studies::farrell_study_schema());
  info.run = [](const StudyContext& ctx, const models::ParameterSet& values) {
    const auto start = std::chrono::steady_clock::now();
    const Scenario& sc = ctx.run.scenario;
    studies::FarrellStudyOptions o = studies::farrell_study_schema().read(values);
    o.scenario = sc.name;
    o.verification.solver = sc.options;
    StudyOutput out = render_farrell_study(ctx, o, studies::run_farrell_study(o));
    out.summary += ", " + seconds_since(start);
    return out;
  };
  return info;
}

StudyInfo visser_study_info() {
  StudyInfo info = describe(
      "visser",
      "Visser et al. SLIP / V-SLIP: passive gait family, reference, speed, cost of transport, closed-loop "
      "multipliers, energy audit, basin slices, rough terrain, swing-leg sweeps",
      "slip.vslip, slip.feet, slip.knees",
      [](std::string_view model) {
        return model == "slip.vslip" || model == "slip.feet" || model == "slip.knees";
      },
      studies::visser_study_schema());
  info.run = [](const StudyContext& ctx, const models::ParameterSet& values) {
    const auto start = std::chrono::steady_clock::now();
    const Scenario& sc = ctx.run.scenario;
    namespace slip = models::slip;
    studies::VisserOptions o = studies::visser_study_schema().read(values);
    o.solver = sc.options;
    StudyOutput out;
    if (sc.model == "slip.vslip") {
      studies::VslipStudyInput in;
      in.scenario = sc.name;
      in.params = slip::slip_params_from(sc.parameters);
      in.gait = slip::slip_gait_from(in.params, sc.parameters);
      in.harmonics = static_cast<int>(sc.parameters.at("harmonics"));
      in.target_speed = sc.parameters.at("target_speed");
      in.start = sc.instance.initial_state.head(5);
      in.run = usable_run(ctx.run);
      in.run_start = sc.instance.initial_state;
      out = render_vslip_study(ctx, in, o, studies::run_vslip_study(in, o));
    } else {
      studies::SwingStudyInput in;
      in.scenario = sc.name;
      const bool feet = sc.model == "slip.feet";
      in.kind = feet ? studies::SwingKind::kFeet : studies::SwingKind::kKnees;
      if (feet)
        in.params.base = slip::slip_feet_params_from(sc.parameters);
      else
        in.params = slip::slip_knees_params_from(sc.parameters);
      in.reference = slip::hip_reference(*slip::slip_reference_from(in.params.base, sc.parameters));
      in.initial_mode = sc.instance.initial_mode;
      in.initial_state = sc.instance.initial_state;
      in.t_end = sc.t_end;
      out = render_swing_study(ctx, o, studies::run_swing_study(in, o));
    }
    out.summary += ", " + seconds_since(start);
    return out;
  };
  return info;
}

}  // namespace stride::cli
