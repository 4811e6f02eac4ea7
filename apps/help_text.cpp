#include "help_text.hpp"

#include <array>
#include <stdexcept>
#include <string>

#include "scenario.hpp"

namespace stride::cli {
namespace {

constexpr std::string_view kAnalysisFormat =
    R"~(Analysis tables of the scenario file (see scenarios/rimless_wheel.toml):
  [analysis]                         required by orbit, floquet, basin and continue
  section_mode = "stance"            mode of the Poincaré section
  section_guard = "impact"           the section is this guard's surface (pre-event states)
  guess = [0.4727, 1.5]              full state near the section, in section_mode
  crossings = 1                      k: period-k orbits (returns per map evaluation)
  max_time = 20.0                    [s] per crossing before "no return"
  failure_guards = ["roll_back"]     guards that mean the system fell
  chart_drop = -1                    state coordinate the chart drops (-1: automatic)
  jacobian = "variational"           "variational" | "finite_differences" (Newton and monodromy)
  both_methods = false               monodromy by the other method too
  solver = "stride"                  "stride" (damped Newton) | "kinsol"
  tolerance = 1e-10                  on |P(z) - z| relative to max(1, |z|)
  max_iterations = 40
  line_search = true
  max_halvings = 10
  [basin]                            required by basin
  sampling = "grid"                  "grid" | "random" | "halton"
  axes = ["theta_dot"]               chart coordinates varied (names or indices), others at the orbit
  ranges = [[0.0, 4.0]]              [lower, upper] per axis (absolute chart coordinates)
  resolution = [401]                 grid points per axis (grid)
  samples = 1000                     number of points (random, halton)
  seed = 1                           random
  steps = 60                         Poincaré-map iterations per sample
  tolerance = 1e-6                   converged when within this of the orbit (chart, max-norm)
  divergence_bound = 1e3             farther from the orbit than this: no_return (default: none)
  line_axis = 0                      index into axes of the line of the basin extent (grid)
  threads = 1                        default of --threads (0: all cores)
  [continuation]                     required by continue
  parameter = "slope"                a model parameter (see `stride models`)
  start = 0.04
  stop = 0.2
  steps = 16                         intervals: steps + 1 orbits
)~";

const std::array<CommandHelp, 10>& table() {
  static const std::array<CommandHelp, 10> help{{
      {"stride", "<command> [options]", "", "Hybrid dynamical systems from the command line.\n",
       "exit codes: 0 success, 1 runtime failure (solver failure, non-finite state, I/O), 2 bad input\n"},
      {"simulate", "simulate SCENARIO.toml [--out DIR] [--backend cvode|odeint]",
       "simulate one scenario file and write its trajectory and events",
       R"~(Simulates the scenario from t = 0 to t_end and writes, into DIR (default "out"):
  <name>_trajectory.csv   time,mode,at_event,<states>: samples every sample_dt plus the
                          pre- and post-event rows of each event (at_event = 1)
  <name>_events.csv       one row per event: time, guard, modes, states before and after
  <name>_events.json      status (reason, time, message), solver counters, final state, events
and prints a one-line summary. A run that stops with zeno or event_limit exits 0 (the status
is printed); solver_failure and non_finite exit 1 (the files are still written).
)~",
       scenario_format_help()},
      {"report", "report [--out DIR] [--scenarios DIR] [--backend cvode|odeint]",
       "run every shipped scenario, check the claims, write a report",
       R"~(Runs every *.toml scenario (in file-name order), writes each run's files into DIR (default
"report"), computes the claims the scenarios list under [report] and writes:
  DIR/claims.json   [{id, description, paper, stride, unit, tolerance, verdict, note}, ...]
                    verdict: reproduced | differs | not-computed
  DIR/*.png         figures from scripts/render_report.py (skipped, with a note, without
                    /usr/bin/python3 and matplotlib; $STRIDE_PYTHON overrides the interpreter)
  DIR/report.md     per-scenario sections, the claims table and the figures
A scenario with an [analysis] table also gets a stability analysis (as stride floquet and
stride basin): the periodic orbit, its Floquet multipliers by both monodromy methods, the
verdict, and with [basin] DIR/<name>_basin.csv, .json (no timings) and .png; report.md shows
them in the scenario's "Stability" subsection.
Exits 0 when every scenario ran, even if a claim differs; 2 if a scenario file is invalid,
1 if a run or a stability analysis failed.
)~",
       ""},
      {"models", "models", "list the registered models and their parameters",
       R"~(Lists the registered models, each with its parameters: name = default, unit ("-": none),
the admissible range ("[" and "]" include the bound, "(" and ")" exclude it) and what the
parameter is. Set them in a scenario's [parameters] table.
)~",
       ""},
      {"orbit", "orbit SCENARIO.toml [--out DIR] [--backend cvode|odeint]",
       "periodic orbit of the scenario's Poincaré section (JSON)",
       R"~(Finds the periodic orbit of the scenario's [analysis] section: damped Newton on P(z) - z in the
section's chart, from `guess`, with P the Poincaré map computed by simulating the full model.
Writes DIR/<name>_orbit.json (default DIR "out"): converged, reason, state, chart_state, period,
monodromy (and monodromy_other with both_methods), multipliers [[re, im], ...], spectral_radius,
verdict (stable | unstable), residual_history, iterations, map_evaluations; prints one line.
Exit codes: 0 converged, 1 not converged or runtime failure (the JSON is still written), 2 bad input.
)~",
       kAnalysisFormat},
      {"floquet", "floquet SCENARIO.toml [--out DIR] [--backend cvode|odeint]",
       "the orbit's monodromy by both methods and its Floquet multipliers (JSON)",
       R"~(Finds the periodic orbit of [analysis] as `stride orbit` does and computes its monodromy matrix
both ways — (b) variational equations with the saltation matrix at every event and (a) central
differences of the Poincaré map — with the Floquet multipliers of each, their relative
difference, the full-state multipliers (the trivial one identified) and the convergence rate.
Writes DIR/<name>_floquet.json (default DIR "out") and prints one line. Exit codes as orbit.
)~",
       kAnalysisFormat},
      {"basin", "basin SCENARIO.toml [--out DIR] [--threads N] [--checkpoint FILE] [--backend cvode|odeint]",
       "basin of attraction of the orbit on its section (CSV, JSON, PNG)",
       R"~(Finds the periodic orbit of [analysis], samples initial conditions on its section as [basin]
says, iterates the Poincaré map from each (full simulation) and classifies it: converged, fell,
no_return, zeno, solver_failure, not_converged, off_section. Writes into DIR (default "out"):
  <name>_basin.csv    index,<axes>,class,steps,distance: one row per sample
  <name>_basin.json   orbit, options, per-class counts, basin fraction, the extent [lo, hi] along
                      the line through the orbit and the relative basin size s_B = (hi - lo)/|z*|
                      (Bauer et al. 2016, eq. (62)), samples/s
  <name>_basin.png    the classified line or slice (scripts/plot_basin.py; skipped, with a note,
                      without /usr/bin/python3 and matplotlib; $STRIDE_PYTHON overrides it)
A progress bar goes to stderr when it is a terminal. The result is the same for any --threads.
Under `mpirun -np N stride basin ...` (a build with MPI) rank r computes samples r, r+N, ... and
rank 0 writes the same files as a serial run.
)~",
       kAnalysisFormat},
      {"continue", "continue SCENARIO.toml [--out DIR] [--backend cvode|odeint]",
       "continuation of the orbit in a model parameter (JSON, CSV)",
       R"~(Natural-parameter continuation of the periodic orbit of [analysis] in the model parameter of
[continuation], from start to stop in `steps` intervals; each orbit's guess is the previous
orbit (extrapolated). Writes DIR/<name>_continuation.json (per point: parameter, converged, state,
period, multipliers [[re, im], ...], spectral_radius, stable, bifurcation: none | fold |
period_doubling | neimark_sacker) and DIR/<name>_continuation.csv, and prints one line.
Exit codes: 0 every point converged, 1 the continuation stopped early (files still written), 2 bad input.
)~",
       kAnalysisFormat},
      {"bauer-structure",
       "bauer-structure [--out FILE] [--cases ID,...] [--degree N] [--n-theta N] [--max-evaluations N]\n"
       "                [--inner-evaluations N] [--initial-step X] [--mesh-tolerance X] [--nlopt "
       "ID,...|none]\n"
       "                [--nlopt-method sbplx|bobyqa] [--threads N] [--checkpoint FILE]",
       "Bauer2016 structure optimization: coupling parameters of Table 3 by pattern search (JSON)",
       R"~(Runs Bauer2016's structure optimization (Sec. 3.2, eq. (74)): for each case (a Table 3 row —
t_lt, t_ls, lt_ls, lt_ls_clutch, lt_lt_lin, lt_lt_nlin, ls_ls_lin, ls_ls_nlin, lt1_ls2_lin,
lt1_ls2_nlin — optionally with joint damping as ID.dJ<d>, e.g. ls_ls_lin.dJ8; default: every row
and ls_ls_lin.dJ8) the coupling parameters β minimizing the mean cost of transport over the 10
speeds 0.4 ... 2.2 m/s, each evaluation running 10 trajectory optimizations (SLSQP, exact
gradients). Outer method: the paper's pattern search (mesh halved on no improvement down to
--mesh-tolerance, default 1e-5 as Table 2) and, for the --nlopt cases (default ls_ls_lin),
NLopt's Sbplx or BOBYQA for comparison. Progress: one line per evaluation on stderr.
Writes FILE (default bauer_structure.json): provenance (command, commit, date), options, and per
case the optimum β, its c_T per speed, evaluation counts and the whole search history; the
report's "Bauer2016 structure" section (scenarios/bauer_structure.toml) reads it.
--checkpoint FILE records every evaluation (checksummed lines); a killed search (SIGINT,
SIGKILL) rerun with the same FILE and options resumes and ends at the same optimum. Results are
identical for any --threads; under `mpirun -np N` (a build with MPI) the inner optimizations are
spread over the ranks (--threads per rank, default 1) and rank 0 writes FILE.
Defaults: --degree 6, --n-theta 101 (the search's resolution; the report re-evaluates the found
β at its own), --inner-evaluations 300, --max-evaluations 400, --initial-step 0.25.
Exit codes: 0 done, 1 a runtime failure (e.g. no feasible uncoupled gait), 2 bad input.
)~",
       ""},
      {"help", "help [COMMAND]", "", "Prints the help of the program or of COMMAND.\n", ""},
  }};
  return help;
}

}  // namespace

const CommandHelp& command_help(std::string_view name) {
  for (const CommandHelp& h : table()) {
    if (h.name == name) return h;
  }
  throw std::logic_error("no help text for command '" + std::string(name) + "'");
}

}  // namespace stride::cli
