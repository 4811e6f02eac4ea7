#include "run.hpp"

#include <chrono>
#include <exception>

#include "error.hpp"
#include "json.hpp"

namespace stride::cli {

std::string RunRecord::mode_name(int index) const {
  const hybrid::HybridSystem& sys = *scenario.instance.system;
  if (index < 0 || index >= sys.num_modes()) return "?";
  return sys.mode(index).name;
}

bool RunRecord::failed() const { return !completed || is_failure(result.status.reason); }

bool is_failure(hybrid::StopReason reason) {
  return reason == hybrid::StopReason::kSolverFailure || reason == hybrid::StopReason::kNonFinite;
}

RunRecord run_scenario(const Scenario& scenario) {
  RunRecord run;
  run.scenario = scenario;
  const auto start = std::chrono::steady_clock::now();
  try {
    hybrid::Simulator simulator(scenario.instance.system, scenario.options);
    run.result =
        simulator.run(scenario.instance.initial_mode, 0.0, scenario.instance.initial_state, scenario.t_end);
    run.completed = true;
  } catch (const std::exception& e) {
    run.error = one_line(e.what());
  }
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

std::string summary_line(const RunRecord& run) {
  std::string line = run.scenario.name + ": ";
  if (!run.completed) return line + "run failed: " + run.error;
  const hybrid::SimulationResult& r = run.result;
  line += std::string(hybrid::to_string(r.status.reason)) + " (" + one_line(r.status.message) + "), " +
          std::to_string(r.trajectory.events.size()) + " events, final time " +
          format_rounded(r.final_time, 10) + " s, " + format_rounded(run.wall_seconds, 2) + " s wall";
  return line;
}

}  // namespace stride::cli
