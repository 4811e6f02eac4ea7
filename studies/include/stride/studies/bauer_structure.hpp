#pragma once
/// \file bauer_structure.hpp
/// Bauer2016's structure optimization (Sec. 3.2, eq. (74)): the parameters β of an elastic
/// coupling (resting angle φ0, stiffness k, exponent ν, transmission ratio i, as the topology
/// has them) minimizing the mean specific cost of transport c̄_T over the n_v̄ = 10 midpoints
/// 0.4, 0.6, …, 2.2 m/s of [0.3, 2.3] m/s, each evaluation running the 10 trajectory
/// optimizations of the inner loop (Sec. 3.1, `optimize_bauer_gait`).
///
/// Outer methods: the paper's pattern search and, for comparison, NLopt's Sbplx or BOBYQA
/// (analysis/derivative_free.hpp), in scaled coordinates x = (φ0 [rad], k/1000 [kN m/rad], ν, i)
/// restricted to the topology's free parameters.
///
/// Noise of the inner loop. The inner optima depend on their starts; an objective that changes
/// when it is re-evaluated at the same β would stall the pattern search (a poll point "wins" by
/// noise). Three rules keep the outer objective a fixed function of the search path:
/// 1. the 10 inner solves of an evaluation start from the optima at the INCUMBENT β (the best
///    point so far; the uncoupled robot's optima for the first evaluation) — fixed seeds, so the
///    inner solves are independent and may run on any worker in any order;
/// 2. a start that gives no feasible gait is retried from the uncoupled optimum at that speed
///    (the better feasible result is kept);
/// 3. every evaluated β is cached (pattern search) and checkpointed: a point is never
///    re-evaluated with other seeds.
/// Results are therefore identical for any number of threads or MPI ranks, and a resumed search
/// replays the same path from the checkpoint.

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "stride/analysis/derivative_free.hpp"
#include "stride/analysis/nonlinear_program.hpp"
#include "stride/models/bauer/coupling_set.hpp"

namespace stride::studies {

/// The free parameters of a coupling, in the order of the search coordinates.
enum class StructureParameter { kRestingAngle, kStiffness, kExponent, kRatio };
/// "phi0", "k", "nu", "i".
std::string to_string(StructureParameter p);

/// One row of Bauer2016 Table 3: a coupling topology with its free parameters and the paper's
/// values (read from the garbled text copy as `reading` says).
struct StructureTopology {
  std::string id;     ///< "t_lt", "t_ls", "lt_ls", "lt_ls_clutch", "lt_lt_lin", "lt_lt_nlin", ...
  std::string label;  ///< "lin. t_lt (within each leg)"
  models::bauer::Coupling coupling = models::bauer::Coupling::kShankShank;
  bool clutch = false;                      ///< the switchable stance-knee spring lt_ls♯ (coupling ignored)
  bool nonlinear = false;                   ///< ν free (Table 3 "nlin.")
  std::vector<StructureParameter> free;     ///< the search coordinates
  models::bauer::CouplingParameters paper;  ///< β of Table 3 (as read)
  double paper_ct_mean = 0;                 ///< c̄_T of Table 3
  double paper_saving = 0;                  ///< Δc̄_T/c̄_T0 of Table 3 (fraction)
  std::string reading;                      ///< how the row was read from the garbled text

  /// The coupling set of parameters β (the clutch for lt_ls♯) plus joint damping d_J.
  [[nodiscard]] models::bauer::CouplingSet coupling_set(const models::bauer::CouplingParameters& beta,
                                                        double joint_damping = 0) const;
  /// β from search coordinates x (size free.size()); the other fields from `base`.
  [[nodiscard]] models::bauer::CouplingParameters parameters(
      const Eigen::VectorXd& x, const models::bauer::CouplingParameters& base) const;
  /// The search coordinates of β.
  [[nodiscard]] Eigen::VectorXd coordinates(const models::bauer::CouplingParameters& beta) const;
  /// The search box: φ0 within ±1 rad of `neutral_phi0`, k ∈ [0, 6] kN m/rad, ν ∈ [1, 3],
  /// i ∈ [0, 1.5]. ν ≥ 1 because the torque of eq. (25) has an infinite slope at φ0 for ν < 1,
  /// which the inner loop's exact gradients cannot carry (every exponent of Table 3 is > 1).
  void bounds(double neutral_phi0, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const;
};

/// The value of one parameter in β (k in N m/rad^ν, φ0 in rad).
double parameter_value(StructureParameter p, const models::bauer::CouplingParameters& beta);
/// The topology's free parameters of β as text, e.g. "k = 2250, i = 0.364" (4 significant digits;
/// `separator` between entries, `equals` between name and value).
std::string describe_beta(const StructureTopology& t, const models::bauer::CouplingParameters& beta,
                          const std::string& separator = ", ", const std::string& equals = " = ");

/// The ten coupled rows of Table 3 (the uncoupled row is the baseline), in the table's order.
const std::vector<StructureTopology>& table3_topologies();
/// The row with this id. \throws std::invalid_argument listing the ids.
const StructureTopology& find_topology(const std::string& id);
/// Table 3's uncoupled c̄_T = 0.06540.
inline constexpr double kTable3UncoupledCt = 0.06540;

/// Runs task(i) for every i in [0, n) and returns the results in index order. `cost` (n
/// entries, any positive scale) estimates each task's work, for load balancing only: a task's
/// result never depends on where or in which order it runs. The thread runner hands the tasks
/// out dynamically, most expensive first; an MPI runner (apps/) assigns them to ranks by the
/// same estimates (longest first, to the least loaded rank) and gathers.
using StructureTaskRunner = std::function<std::vector<std::vector<double>>(
    long n, const std::function<std::vector<double>(long)>& task, const std::vector<double>& cost)>;
/// The order in which to start the tasks: by decreasing cost, ties by index.
std::vector<long> tasks_by_cost(const std::vector<double>& cost);
/// Longest-processing-time assignment of the tasks to `workers`: each task, by decreasing cost,
/// goes to the worker with the least total cost so far (ties: the lowest worker).
std::vector<std::vector<long>> assign_by_cost(const std::vector<double>& cost, int workers);
/// Dynamic scheduling over `threads` workers (0: all cores).
StructureTaskRunner thread_task_runner(int threads);

/// One search: a topology at a joint damping.
struct StructureCase {
  std::string topology;                  ///< a table3_topologies() id
  double joint_damping = 0;              ///< d_J [N m s/rad] (Sec. 4.3: 8)
  [[nodiscard]] std::string id() const;  ///< "ls_ls_lin", or "ls_ls_lin.dJ8" with damping
};

/// Options of run_structure_search.
struct StructureSearchOptions {
  static analysis::NlpOptions default_nlp();
  std::vector<StructureCase> cases;  ///< default: every Table 3 row undamped, then ls_ls_lin at d_J = 8
  std::vector<double> speeds;        ///< default: the 10 midpoints 0.4 … 2.2 m/s (eq. (74))
  int degree = 6;                    ///< n_α of the search (the report re-evaluates at its own)
  int n_theta = 101;                 ///< n_θ of the search
  analysis::NlpOptions nlp = default_nlp();
  double initial_step = 0.25;    ///< Δ0 in the scaled coordinates
  double mesh_tolerance = 1e-5;  ///< To1Mesh (Table 2)
  int max_evaluations = 400;     ///< outer evaluations per search at most
  /// Cases also searched by NLopt for comparison (ids as StructureCase::id()).
  std::vector<std::string> nlopt_cases = {"ls_ls_lin"};
  analysis::NloptMethod nlopt_method = analysis::NloptMethod::kSbplx;
  std::filesystem::path checkpoint;  ///< empty: none
  bool checkpoint_writer = true;     ///< false: read the checkpoint, never append (MPI ranks > 0)
  int threads = 0;                   ///< 0: all cores (ignored when `runner` is set)
  StructureTaskRunner runner;        ///< empty: thread_task_runner(threads)
  std::function<void(const std::string&)> progress;  ///< one line per outer evaluation (may be empty)
  /// \throws std::invalid_argument naming the offending option.
  void validate() const;
};

/// One outer evaluation: c̄_T at β and the 10 inner optima.
struct StructureEvaluation {
  Eigen::VectorXd x;                   ///< search coordinates
  double ct_mean = 0, estat_mean = 0;  ///< +inf when an inner solve has no feasible gait
  std::vector<double> ct, estat;       ///< per speed
  std::vector<char> feasible;          ///< per speed
  std::vector<Eigen::VectorXd> p;      ///< inner optima per speed (GaitProblem parameters)
  int inner_evaluations = 0;           ///< SLSQP model evaluations of the 10 solves
  std::vector<double> cost;  ///< per speed: SLSQP evaluations, for load balancing (empty from a checkpoint)
  bool from_checkpoint = false;
};

/// The outcome of one method on one case.
struct StructureOptimum {
  analysis::DerivativeFreeResult search;   ///< the outer run (its history: every evaluation)
  models::bauer::CouplingParameters beta;  ///< β at the optimum
  StructureEvaluation at;                  ///< the optimum's evaluation
};

/// Everything a case's search produced.
struct StructureCaseResult {
  StructureCase c;
  Eigen::VectorXd start;  ///< the neutral start (coordinates)
  StructureOptimum pattern;
  std::optional<StructureOptimum> nlopt;
  double baseline_ct_mean = 0;  ///< the uncoupled robot at the same d_J and resolution
  int resumed = 0;              ///< evaluations taken from the checkpoint
  /// Wall time of the start's evaluation (its 10 inner optimizations) [s]; 0 when it came from
  /// the checkpoint. For benchmarks (bench/run_structure_bench.sh), never for the report.
  double start_seconds = 0;
};

/// The search.
struct StructureSearchResult {
  std::vector<StructureCaseResult> cases;
  double seconds = 0;
};

/// Runs every case. \throws std::invalid_argument for invalid options, std::runtime_error for a
/// checkpoint of another search or a corrupt one (the message says which line).
StructureSearchResult run_structure_search(const StructureSearchOptions& options);

}  // namespace stride::studies
