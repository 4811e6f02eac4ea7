#include "commands.hpp"

#include <iostream>

#include "error.hpp"
#include "json.hpp"
#include "output.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "stride/models/registry.hpp"

namespace stride::cli {

int command_simulate(const ScenarioArguments& args) {
  if (args.backend) parse_backend(*args.backend);  // before reading the file
  Scenario scenario = load_scenario(args.scenario);
  if (args.backend) override_backend(scenario, *args.backend);
  make_output_dir(args.out_dir);

  const RunRecord run = run_scenario(scenario);
  const OutputFiles files = write_run_outputs(run, args.out_dir);
  std::cout << summary_line(run) << "\n";
  if (!run.completed) {
    std::cerr << "stride: error: " << scenario.path.string() << ": simulation failed: " << run.error << "\n";
    return kExitRuntime;
  }
  if (is_failure(run.result.status.reason)) {
    std::cerr << "stride: error: " << scenario.name << ": " << hybrid::to_string(run.result.status.reason)
              << " at t = " << format_rounded(run.result.status.time, 10) << ": "
              << one_line(run.result.status.message) << " (results written to " << args.out_dir.string()
              << ")\n";
    return kExitRuntime;
  }
  return kExitOk;
}

int command_models() {
  bool first = true;
  for (const models::ModelInfo& m : models::model_registry()) {
    std::cout << (first ? "" : "\n") << m.name << ": " << m.description << "\n"
              << models::parameter_listing(m.fields);
    first = false;
  }
  return kExitOk;
}

}  // namespace stride::cli
