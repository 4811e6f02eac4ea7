#include "output.hpp"

#include <algorithm>
#include <fstream>
#include <system_error>

#include "error.hpp"
#include "json.hpp"
#include "stride/analysis/sampling.hpp"

namespace stride::cli {
namespace {

/// A CSV field: quoted when it holds a comma, quote or line break.
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  return out + "\"";
}

/// Column names for states: the model's names, then x<i> for any extra dimension a later mode has.
std::vector<std::string> state_columns(const RunRecord& run, Eigen::Index dimension) {
  std::vector<std::string> names = run.scenario.instance.state_names;
  for (auto i = static_cast<Eigen::Index>(names.size()); i < dimension; ++i)
    names.push_back("x" + std::to_string(i));
  return names;
}

std::ofstream open_for_writing(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw RuntimeFailure("cannot write " + path.string());
  return out;
}

void close_checked(std::ofstream& out, const std::filesystem::path& path) {
  out.close();
  if (!out) throw RuntimeFailure("error while writing " + path.string());
}

void write_state_cells(std::ostream& out, const hybrid::Vector& x, size_t columns) {
  for (size_t i = 0; i < columns; ++i) {
    out << ',';
    if (static_cast<Eigen::Index>(i) < x.size()) out << format_number(x[static_cast<Eigen::Index>(i)]);
  }
}

void write_trajectory_csv(const RunRecord& run, const std::filesystem::path& path) {
  const hybrid::HybridTrajectory& traj = run.result.trajectory;
  std::vector<analysis::TrajectorySample> rows;
  try {
    rows = analysis::sample_trajectory(traj, run.scenario.sample_dt);
  } catch (const std::exception& e) {
    throw RuntimeFailure("cannot sample the trajectory of " + run.scenario.name + ": " + e.what());
  }
  Eigen::Index dimension = 0;
  for (const auto& row : rows) dimension = std::max(dimension, row.state.size());
  const auto names = state_columns(run, dimension);
  std::ofstream out = open_for_writing(path);
  out << "time,mode,at_event";
  for (const auto& n : names) out << ',' << csv_field(n);
  out << '\n';
  for (const auto& row : rows) {
    out << format_number(row.time) << ',' << csv_field(run.mode_name(row.mode)) << ','
        << (row.at_event ? 1 : 0);
    write_state_cells(out, row.state, names.size());
    out << '\n';
  }
  close_checked(out, path);
}

void write_events_csv(const RunRecord& run, const std::filesystem::path& path) {
  const auto& events = run.result.trajectory.events;
  Eigen::Index dimension = 0;
  for (const auto& ev : events)
    dimension = std::max({dimension, ev.state_before.size(), ev.state_after.size()});
  if (events.empty()) dimension = static_cast<Eigen::Index>(run.scenario.instance.state_names.size());
  const auto names = state_columns(run, dimension);
  std::ofstream out = open_for_writing(path);
  out << "index,time,guard,mode_before,mode_after,terminal";
  for (const auto& n : names) out << ',' << csv_field(n + "_before");
  for (const auto& n : names) out << ',' << csv_field(n + "_after");
  out << '\n';
  for (size_t k = 0; k < events.size(); ++k) {
    const hybrid::EventRecord& ev = events[k];
    out << k << ',' << format_number(ev.time) << ',' << csv_field(ev.guard_name) << ','
        << csv_field(run.mode_name(ev.mode_before)) << ',' << csv_field(run.mode_name(ev.mode_after)) << ','
        << (ev.terminal ? 1 : 0);
    write_state_cells(out, ev.state_before, names.size());
    write_state_cells(out, ev.state_after, names.size());
    out << '\n';
  }
  close_checked(out, path);
}

void write_solver(JsonWriter& json, const hybrid::SimulatorOptions& o) {
  json.key("solver").begin_object();
  json.field("backend", backend_name(o.backend));
  if (o.backend == hybrid::Backend::kCvode) {
    json.field("method", method_name(o.cvode_method));
    json.field("linear_solver", linear_solver_name(o.linear_solver));
  } else {
    json.field("stepper", stepper_name(o.odeint_stepper));
  }
  json.field("rtol", o.rtol).field("atol", o.atol).field("max_step", o.max_step);
  json.field("max_events", o.max_events);
  json.field("zeno_min_interval", o.zeno_min_interval).field("zeno_event_count", o.zeno_event_count);
  json.end_object();
}

void write_events_json(const RunRecord& run, const std::filesystem::path& path) {
  const Scenario& s = run.scenario;
  const hybrid::SimulationResult& r = run.result;
  std::ofstream out = open_for_writing(path);
  JsonWriter json(out);
  json.begin_object();
  json.field("scenario", s.name).field("model", s.model).field("t_end", s.t_end);
  json.key("parameters").begin_object();
  for (const auto& [name, value] : s.parameters) json.field(name, value);
  json.end_object();
  write_solver(json, s.options);
  json.field("state_names", s.instance.state_names);
  json.field("completed", run.completed);
  if (!run.completed) {
    json.key("status").begin_object();
    json.field("reason", "exception").key("time").null();
    json.field("message", run.error).end_object();
    json.end_object();
    close_checked(out, path);
    return;
  }
  json.key("status").begin_object();
  json.field("reason", hybrid::to_string(r.status.reason)).field("time", r.status.time);
  json.field("message", r.status.message).field("ok", r.status.ok());
  if (r.status.guard) {
    json.field("guard", r.status.guard_name).field("guard_index", static_cast<long>(*r.status.guard));
    json.field("guard_mode", run.mode_name(r.status.guard_mode));
  }
  json.end_object();
  json.key("counters").begin_object();
  json.field("rhs_evaluations", r.counters.rhs_evaluations);
  json.field("jacobian_evaluations", r.counters.jacobian_evaluations);
  json.field("guard_evaluations", r.counters.guard_evaluations);
  json.field("steps", r.counters.steps).field("segments", r.counters.segments);
  json.end_object();
  json.key("final").begin_object();
  json.field("time", r.final_time).field("mode", run.mode_name(r.final_mode)).field("state", r.final_state);
  json.end_object();
  json.field("event_count", static_cast<long>(r.trajectory.events.size()));
  json.key("events").begin_array();
  for (const hybrid::EventRecord& ev : r.trajectory.events) {
    const hybrid::Mode& mode = s.instance.system->mode(ev.mode_before);
    std::vector<std::string> crossing;
    for (const int g : ev.crossing_guards) {
      crossing.push_back(g >= 0 && g < static_cast<int>(mode.guards.size())
                             ? mode.guards[static_cast<size_t>(g)].name
                             : "?");
    }
    json.begin_object();
    json.field("time", ev.time).field("guard", ev.guard_name).field("crossing_guards", crossing);
    json.field("mode_before", run.mode_name(ev.mode_before))
        .field("mode_after", run.mode_name(ev.mode_after));
    json.field("terminal", ev.terminal);
    json.field("direction", ev.direction == hybrid::Crossing::kRising ? "rising" : "falling");
    json.field("state_before", ev.state_before).field("state_after", ev.state_after);
    json.end_object();
  }
  json.end_array();
  json.end_object();
  close_checked(out, path);
}

}  // namespace

OutputFiles output_files(const std::filesystem::path& dir, const std::string& name) {
  return {dir / (name + "_trajectory.csv"), dir / (name + "_events.csv"), dir / (name + "_events.json")};
}

void make_output_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw RuntimeFailure("cannot create output directory " + dir.string() + (ec ? ": " + ec.message() : ""));
  }
}

OutputFiles write_run_outputs(const RunRecord& run, const std::filesystem::path& dir) {
  const OutputFiles files = output_files(dir, run.scenario.name);
  if (run.completed) {
    write_trajectory_csv(run, files.trajectory_csv);
    write_events_csv(run, files.events_csv);
  } else {
    // No trajectory: do not leave the tables of an earlier run next to this run's JSON.
    std::error_code ec;
    std::filesystem::remove(files.trajectory_csv, ec);
    std::filesystem::remove(files.events_csv, ec);
  }
  write_events_json(run, files.events_json);
  return files;
}

}  // namespace stride::cli
