#include "command_line.hpp"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "analysis_commands.hpp"
#include "args.hpp"
#include "commands.hpp"
#include "error.hpp"
#include "help_text.hpp"
#include "mpi_basin.hpp"
#include "report.hpp"
#include "structure_command.hpp"

namespace stride::cli {
namespace {

/// Column of the descriptions in the option and command lists.
constexpr std::size_t kColumn = 27;

/// "  name   description" with the description at kColumn (on the next line when the name is long).
void list_line(std::ostream& out, const std::string& name, const std::string& description) {
  std::string line = "  " + name;
  line +=
      line.size() + 1 < kColumn ? std::string(kColumn - line.size(), ' ') : "\n" + std::string(kColumn, ' ');
  for (const char c : description) {
    line += c;
    if (c == '\n') line += std::string(kColumn, ' ');
  }
  out << line << "\n";
}

/// `stride <command> --help`: usage and prose (help_text.hpp), the commands (for the program), the
/// positional arguments and options as CLI11 declares them, then the footer.
class HelpFormatter : public CLI::FormatterBase {
 public:
  std::string make_help(const CLI::App* app, std::string, CLI::AppFormatMode) const override {
    const bool program = app->get_parent() == nullptr;
    const CommandHelp& help = command_help(program ? "stride" : app->get_name());
    std::ostringstream out;
    out << "usage: stride " << help.synopsis << "\n\n" << help.text;
    if (program) {
      out << "\ncommands:\n";
      for (const CLI::App* sub :
           app->get_subcommands([](const CLI::App* s) { return !s->get_group().empty(); }))
        list_line(out, usage_name(*sub), std::string(command_help(sub->get_name()).summary));
    }
    const auto positionals = app->get_options([](const CLI::Option* o) { return o->get_positional(); });
    if (!positionals.empty()) {
      out << "\narguments:\n";
      for (const CLI::Option* o : positionals) list_line(out, o->get_name(true), o->get_description());
    }
    out << "\noptions:\n";
    for (const CLI::Option* o : app->get_options([](const CLI::Option* o) { return !o->get_positional(); })) {
      std::string name = o->get_name(false, true);
      for (std::size_t i = name.find(','); i != std::string::npos; i = name.find(',', i + 2))
        name.insert(i + 1, " ");
      if (!o->get_type_name().empty()) name += " " + o->get_type_name();
      list_line(out, name, o->get_description());
    }
    if (!help.footer.empty()) out << "\n" << help.footer;
    return out.str();
  }

  /// "simulate SCENARIO.toml": a command with its positional argument.
  static std::string usage_name(const CLI::App& sub) {
    std::string name = sub.get_name();
    for (const CLI::Option* o : sub.get_options([](const CLI::Option* o) { return o->get_positional(); }))
      name += " " + o->get_name(true);
    return name;
  }
};

/// `--name VALUE`: stored by `store`; an empty VALUE is refused.
CLI::Option* value_option(CLI::App& app, const std::string& name, const std::string& value_name,
                          const std::string& doc, std::function<void(const std::string&)> store) {
  return app
      .add_option_function<std::string>(
          name,
          [name, store = std::move(store)](const std::string& value) {
            if (value.empty()) throw InputError("option " + name + " needs a non-empty value");
            store(value);
          },
          doc)
      ->type_name(value_name);
}

/// An integer in [lo, hi] or a finite positive number, for the options of bauer-structure.
int parse_int(const std::string& name, const std::string& v, int lo, int hi) {
  int n = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
  if (ec != std::errc() || end != v.data() + v.size() || n < lo || n > hi)
    throw InputError(name + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got '" + one_line(v) + "'");
  return n;
}
double parse_positive(const std::string& name, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !(x > 0) || !std::isfinite(x))
    throw InputError(name + " must be a positive number, got '" + one_line(v) + "'");
  return x;
}
std::vector<std::string> split_list(const std::string& v) {
  std::vector<std::string> out;
  std::stringstream in(v);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// The options of `stride bauer-structure`.
void structure_options(CLI::App& app, StructureArguments& a) {
  value_option(app, "--out", "FILE", "result file (default bauer_structure.json)",
               [&a](const std::string& v) { a.out = v; });
  value_option(app, "--cases", "ID,...", "Table 3 rows (ID or ID.dJ<d>; default all and ls_ls_lin.dJ8)",
               [&a](const std::string& v) { a.cases = split_list(v); });
  value_option(app, "--degree", "N", "Bézier degree of the search (default 6)",
               [&a](const std::string& v) { a.degree = parse_int("--degree", v, 3, 32); });
  value_option(app, "--n-theta", "N", "samples of θ of the search (default 101)",
               [&a](const std::string& v) { a.n_theta = parse_int("--n-theta", v, 3, 100001); });
  value_option(
      app, "--max-evaluations", "N", "outer evaluations per search at most (default 400)",
      [&a](const std::string& v) { a.max_evaluations = parse_int("--max-evaluations", v, 1, 1000000); });
  value_option(
      app, "--inner-evaluations", "N", "SLSQP evaluations per inner solve at most (default 300)",
      [&a](const std::string& v) { a.inner_evaluations = parse_int("--inner-evaluations", v, 1, 1000000); });
  value_option(app, "--initial-step", "X", "initial mesh (scaled coordinates; default 0.25)",
               [&a](const std::string& v) { a.initial_step = parse_positive("--initial-step", v); });
  value_option(app, "--mesh-tolerance", "X", "stop when the mesh is below X (default 1e-5, Table 2)",
               [&a](const std::string& v) { a.mesh_tolerance = parse_positive("--mesh-tolerance", v); });
  value_option(app, "--nlopt", "ID,...",
               "cases also searched by NLopt (default ls_ls_lin; none: no comparison)",
               [&a](const std::string& v) { a.nlopt_cases = split_list(v); });
  value_option(app, "--nlopt-method", "NAME", "sbplx (default) or bobyqa",
               [&a](const std::string& v) { a.nlopt_method = v; });
  value_option(app, "--threads", "N", "worker threads (per rank under MPI; default all cores, 1 under MPI)",
               [&a](const std::string& v) { a.threads = parse_int("--threads", v, 0, 1024); });
  value_option(app, "--checkpoint", "FILE", "record every evaluation in FILE and resume from it",
               [&a](const std::string& v) { a.checkpoint = v; });
}

/// --out and --backend, shared by every command that reads a scenario.
void scenario_options(CLI::App& app, ScenarioArguments& a, std::vector<std::string>& scenarios) {
  app.add_option("SCENARIO.toml", scenarios, "the scenario file (format below)")->type_name("");
  value_option(app, "--out", "DIR", "output directory (created if needed; default \"out\")",
               [&a](const std::string& v) { a.out_dir = v; });
  value_option(app, "--backend", "NAME", "override [solver] backend: cvode | odeint",
               [&a](const std::string& v) { a.backend = v; });
}

/// The one scenario file of `command`. \throws InputError for none or several.
std::filesystem::path one_scenario(const std::vector<std::string>& scenarios, const std::string& command) {
  if (scenarios.empty())
    throw InputError(command + " needs a scenario file (see stride " + command + " --help)");
  if (scenarios.size() > 1)
    throw InputError(command + " takes one scenario file, got " + std::to_string(scenarios.size()));
  return scenarios.front();
}

/// The first argument CLI11 could not place: an unknown option, or a positional argument of a
/// command that takes none. \throws InputError naming it.
void refuse_extras(const CLI::App& app, const std::string& command) {
  const std::vector<std::string> extras = app.remaining();
  if (extras.empty()) return;
  const std::string& first = extras.front();
  if (first.size() > 1 && first[0] == '-') {
    if (command.empty()) throw InputError("unknown option '" + one_line(first) + "' (see stride --help)");
    throw InputError("unknown option '" + one_line(first) + "' for 'stride " + command + "' (see stride " +
                     command + " --help)");
  }
  if (command.empty()) {
    std::string names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App* s) { return !s->get_group().empty(); }))
      names += (names.empty() ? "" : ", ") + sub->get_name();
    throw InputError("unknown command '" + one_line(first) + "' (commands: " + names +
                     "; see stride --help)");
  }
  throw InputError(command + " takes no positional argument, got '" + one_line(first) + "'");
}

/// A CLI11 parse error in the program's words. ArgumentMismatch means an option given twice
/// (its count is above one) or, else, a value missing at the end of the command line.
InputError translate(const CLI::ParseError& e, const CLI::App& app, int argc, const char* const* argv) {
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr) {
    std::vector<const CLI::App*> apps{&app};
    for (const CLI::App* sub : app.get_subcommands()) apps.push_back(sub);
    for (const CLI::App* a : apps) {
      for (const CLI::Option* o : a->get_options()) {
        if (o->count() > 1 && !o->get_positional())
          return InputError("option " + o->get_name() + " given twice");
      }
    }
    std::string last = argc > 1 ? argv[argc - 1] : "";
    last = last.substr(0, last.find('='));
    return InputError("option " + one_line(last) + " needs a value");
  }
  return InputError(one_line(e.what()) + " (see stride --help)");
}

}  // namespace

int run_command_line(int argc, const char* const* argv) {
  CLI::App app("", "stride");
  app.formatter(std::make_shared<HelpFormatter>());
  app.set_help_flag("-h,--help", "show this help (also `stride <command> --help`)");
  app.allow_extras();
  app.require_subcommand(0, 1);
  bool version = false;
  app.add_flag("--version", version, "print the version");

  const auto command = [&app](const std::string& name) {
    CLI::App* sub = app.add_subcommand(name, std::string(command_help(name).summary));
    sub->set_help_flag("-h,--help", "show this help");
    sub->allow_extras();
    return sub;
  };
  std::vector<std::string> scenarios;
  ScenarioArguments scenario_args;
  CLI::App* simulate = command("simulate");
  scenario_options(*simulate, scenario_args, scenarios);

  ReportOptions report_options;
  CLI::App* report = command("report");
  value_option(*report, "--out", "DIR", "output directory (created if needed; default \"report\")",
               [&](const std::string& v) { report_options.out_dir = v; });
  value_option(*report, "--scenarios", "DIR", "scenario directory (default: the shipped scenarios/)",
               [&](const std::string& v) { report_options.scenarios_dir = v; });
  value_option(*report, "--backend", "NAME", "force the backend of every scenario: cvode | odeint",
               [&](const std::string& v) { report_options.backend = v; });

  CLI::App* models_command = command("models");

  std::vector<CLI::App*> analysis;
  for (const char* name : {"orbit", "floquet"}) {
    analysis.push_back(command(name));
    scenario_options(*analysis.back(), scenario_args, scenarios);
  }
  BasinArguments basin_args;
  CLI::App* basin = command("basin");
  scenario_options(*basin, basin_args, scenarios);
  value_option(*basin, "--threads", "N",
               "worker threads per process (default [basin] threads, else 1; 0: all cores)",
               [&](const std::string& v) {
                 int n = -1;
                 const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
                 if (ec != std::errc() || end != v.data() + v.size() || n < 0 || n > 1024)
                   throw InputError("--threads must be an integer in [0, 1024], got '" + one_line(v) + "'");
                 basin_args.threads = n;
               });
  value_option(*basin, "--checkpoint", "FILE",
               "append finished samples to FILE and skip those it already holds, so\nthat a killed run "
               "(SIGINT, SIGKILL) resumes; a FILE from another run\n(other scenario or options) is refused. "
               "Under MPI: FILE.rank<r>.",
               [&](const std::string& v) { basin_args.checkpoint = v; });
  StructureArguments structure_args;
  CLI::App* structure = command("bauer-structure");
  structure_options(*structure, structure_args);
  CLI::App* continuation = command("continue");
  scenario_options(*continuation, scenario_args, scenarios);

  std::vector<std::string> help_topic;
  CLI::App* help = command("help");
  help->group("");  // hidden: `stride help [COMMAND]` is `stride [COMMAND] --help`
  help->add_option("COMMAND", help_topic, "the command");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    if (!secondary_rank()) std::cout << app.help();
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    throw translate(e, app, argc, argv);
  }
  const std::vector<CLI::App*> chosen = app.get_subcommands();
  refuse_extras(app, "");
  if (chosen.empty()) {
    if (version) {
      std::cout << "stride " << STRIDE_VERSION << "\n";
      return kExitOk;
    }
    if (!secondary_rank()) std::cerr << app.help();
    return kExitInput;
  }
  CLI::App* sub = chosen.front();
  refuse_extras(*sub, sub->get_name());
  if (sub == help) {
    if (help_topic.size() > 1)
      throw InputError("help takes one command, got " + std::to_string(help_topic.size()));
    const CLI::App* topic = &app;
    if (!help_topic.empty()) {
      topic = nullptr;
      for (const CLI::App* c : app.get_subcommands([](const CLI::App* s) { return !s->get_group().empty(); }))
        if (c->get_name() == help_topic.front()) topic = c;
      if (topic == nullptr)
        throw InputError("unknown command '" + one_line(help_topic.front()) + "' (see stride --help)");
    }
    if (!secondary_rank()) std::cout << app.get_formatter()->make_help(topic, "", CLI::AppFormatMode::Normal);
    return kExitOk;
  }
  if (sub == report) return run_report(report_options);
  if (sub == models_command) return command_models();
  if (sub == structure) {
    for (int k = 0; k < argc; ++k) structure_args.command_line += (k ? " " : "") + std::string(argv[k]);
    return command_bauer_structure(structure_args);
  }
  if (sub == basin) {
    basin_args.scenario = one_scenario(scenarios, "basin");
    return command_basin(basin_args);
  }
  scenario_args.scenario = one_scenario(scenarios, sub->get_name());
  if (sub == simulate) return command_simulate(scenario_args);
  if (sub == continuation) return command_continue(scenario_args);
  return sub == analysis[1] ? command_floquet(scenario_args) : command_orbit(scenario_args);
}

}  // namespace stride::cli
