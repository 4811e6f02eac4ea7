// Bauer2016 Sec. 3.2: the structure optimization (outer loop over β, inner trajectory
// optimizations per speed). See bauer_structure.hpp for the rules that keep it deterministic.
#include "stride/studies/bauer_structure.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "bauer_structure_checkpoint.hpp"
#include "stride/analysis/parallel.hpp"
#include "stride/studies/bauer_study.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {

using models::bauer::CouplingParameters;
using models::bauer::CouplingSet;
using models::bauer::GaitProblem;
using models::bauer::GaitProblemSpec;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> midpoints() {
  std::vector<double> v;
  for (int k = 0; k < 10; ++k) v.push_back(0.4 + 0.2 * k);
  return v;
}

}  // namespace

analysis::NlpOptions StructureSearchOptions::default_nlp() {
  analysis::NlpOptions o = BauerStudyOptions::default_nlp();
  o.max_evaluations = 300;
  return o;
}

std::vector<long> tasks_by_cost(const std::vector<double>& cost) {
  std::vector<long> order(cost.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<long>(i);
  std::stable_sort(order.begin(), order.end(), [&cost](long a, long b) {
    return cost[static_cast<std::size_t>(a)] > cost[static_cast<std::size_t>(b)];
  });
  return order;
}

std::vector<std::vector<long>> assign_by_cost(const std::vector<double>& cost, int workers) {
  std::vector<std::vector<long>> out(static_cast<std::size_t>(std::max(1, workers)));
  std::vector<double> load(out.size(), 0.0);
  for (const long i : tasks_by_cost(cost)) {
    const auto w = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    out[w].push_back(i);
    load[w] += cost[static_cast<std::size_t>(i)];
  }
  return out;
}

StructureTaskRunner thread_task_runner(int threads) {
  const int workers = analysis::resolve_threads(threads);
  return [workers](long n, const std::function<std::vector<double>(long)>& task,
                   const std::vector<double>& cost) {
    std::vector<std::vector<double>> out(static_cast<std::size_t>(std::max(0L, n)));
    std::vector<double> c = cost;
    c.resize(out.size(), 1.0);
    const std::vector<long> order = tasks_by_cost(c);
    std::atomic<std::size_t> next{0};
    // Dynamic: each worker takes the next most expensive task (results do not depend on it).
    analysis::parallel_for(std::min<long>(workers, n), workers, [&](long, int) {
      for (std::size_t k = next++; k < order.size(); k = next++) {
        const auto i = static_cast<std::size_t>(order[k]);
        out[i] = task(order[k]);
      }
    });
    return out;
  };
}

void StructureSearchOptions::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("structure search: " + what); };
  for (const auto& c : cases) {
    find_topology(c.topology);
    if (!(c.joint_damping >= 0) || !std::isfinite(c.joint_damping))
      bad("joint_damping of " + c.topology + " must be finite and >= 0");
  }
  for (std::size_t i = 0; i < speeds.size(); ++i)
    if (!(speeds[i] > 0) || !std::isfinite(speeds[i]) || (i > 0 && !(speeds[i] > speeds[i - 1])))
      bad("speeds must be positive and strictly increasing");
  GaitProblemSpec spec;
  spec.degree = degree;
  spec.n_theta = n_theta;
  spec.validate();
  nlp.validate();
  analysis::DerivativeFreeOptions d;
  d.lower = Eigen::VectorXd::Zero(1);
  d.upper = Eigen::VectorXd::Ones(1);
  d.initial_step = initial_step;
  d.mesh_tolerance = mesh_tolerance;
  d.max_evaluations = max_evaluations;
  d.validate(1);
  if (!runner) analysis::resolve_threads(threads);
}

namespace {

StructureSearchOptions with_defaults(StructureSearchOptions o) {
  if (o.speeds.empty()) o.speeds = midpoints();
  if (o.cases.empty()) {
    for (const auto& t : table3_topologies()) o.cases.push_back({t.id, 0.0});
    o.cases.push_back({"ls_ls_lin", 8.0});  // Sec. 4.3, d_J = 8 N m s/rad
  }
  return o;
}

// Everything that determines an evaluation's values (not max_evaluations or the case list).
std::uint64_t identity_hash(const StructureSearchOptions& o) {
  std::ostringstream s;
  s << "stride-structure v1 degree " << o.degree << " n_theta " << o.n_theta << " speeds";
  for (const double v : o.speeds) s << ' ' << detail::hex_double(v);
  s << " nlp " << detail::hex_double(o.nlp.ftol_rel) << ' ' << detail::hex_double(o.nlp.xtol_rel) << ' '
    << detail::hex_double(o.nlp.constraint_tolerance) << ' ' << o.nlp.max_evaluations << ' '
    << detail::hex_double(o.nlp.max_seconds) << " mesh " << detail::hex_double(o.initial_step) << ' '
    << detail::hex_double(o.mesh_tolerance) << " nlopt " << static_cast<int>(o.nlopt_method);
  return analysis::fnv1a(s.str());
}

// The uncoupled robot at one joint damping: its optima at every speed (the first seeds).
struct Baseline {
  std::vector<Eigen::VectorXd> p;
  std::vector<std::vector<double>> q_mean;  // per speed: mean Bauer configuration over the step
  std::vector<double> cost;                 // per speed: SLSQP evaluations of the solve
  double ct_mean = kInf;
};

Baseline compute_baseline(const StructureSearchOptions& o, double damping) {
  BauerStudyOptions b;
  BauerConfiguration c{"noec", "without coupling", {}};
  c.couplings.joint_damping = damping;
  b.configurations = {c};
  b.speeds = o.speeds;
  b.degree = o.degree;
  b.n_theta = o.n_theta;
  b.nlp = o.nlp;
  b.verify = false;
  b.threads = 1;
  const BauerStudyResult r = run_bauer_study(b);
  Baseline out;
  double sum = 0;
  bool ok = true;
  const GaitProblem problem = [&] {
    GaitProblemSpec spec;
    spec.couplings = c.couplings;
    spec.degree = o.degree;
    spec.n_theta = o.n_theta;
    return GaitProblem(spec);
  }();
  for (const BauerSpeedResult& s : r.configurations[0].speeds) {
    out.cost.push_back(std::max(1, s.nlp.evaluations));
    if (!s.feasible) {
      ok = false;
      out.p.emplace_back();
      out.q_mean.emplace_back();
      continue;
    }
    out.p.push_back(problem.parameters(s.gait.gait));
    const Eigen::VectorXd qm = s.gait.q.rowwise().mean();
    out.q_mean.emplace_back(qm.data(), qm.data() + qm.size());
    sum += s.gait.energies.c_t;
  }
  if (ok) out.ct_mean = sum / static_cast<double>(o.speeds.size());
  return out;
}

// The resting angle at which the spring is relaxed on average over the uncoupled gaits (the
// neutral start of φ0), for the start ratio i.
double neutral_resting_angle(const StructureTopology& t, const Baseline& base, double ratio) {
  if (t.clutch || !models::bauer::coupling_has_resting_angle(t.coupling)) return 0.0;
  CouplingParameters p = t.paper;
  p.ratio = ratio;
  const auto springs = models::bauer::relative_angles(p);
  double sum = 0;
  int n = 0;
  for (const auto& q : base.q_mean) {
    if (q.empty()) continue;
    const models::bauer::BauerVector<double> qb = Eigen::Map<const Eigen::Matrix<double, 5, 1>>(q.data());
    for (int k = 0; k < springs.count; ++k, ++n)
      sum += models::bauer::relative_angle(springs.angle[static_cast<std::size_t>(k)], qb);
  }
  return n > 0 ? sum / n : 0.0;
}

// One inner solve: [feasible, c_T, e_stat, evaluations, p...].
std::vector<double> inner_solve(const StructureSearchOptions& o, const CouplingSet& set, double speed,
                                const Eigen::VectorXd& seed, const Eigen::VectorXd& fallback) {
  GaitProblemSpec spec;
  spec.couplings = set;
  spec.degree = o.degree;
  spec.n_theta = o.n_theta;
  spec.target_speed = speed;
  const GaitProblem problem(spec);
  std::optional<BauerGaitSolve> best;
  int evaluations = 0;
  for (const Eigen::VectorXd* start : {&seed, &fallback}) {
    if (start->size() != problem.num_parameters()) continue;
    if (start == &fallback && best && best->feasible) break;
    if (start == &fallback && fallback.isApprox(seed, 0.0)) break;
    BauerGaitSolve s = optimize_bauer_gait(problem, *start, o.nlp);
    evaluations += s.nlp.evaluations;
    if (!best || (s.feasible && (!best->feasible || s.gait.energies.c_t < best->gait.energies.c_t)))
      best = std::move(s);
  }
  std::vector<double> out{0.0, kInf, kInf, static_cast<double>(evaluations)};
  if (!best) return out;
  out[0] = best->feasible ? 1.0 : 0.0;
  out[1] = best->feasible ? best->gait.energies.c_t : kInf;
  out[2] = best->feasible ? best->gait.energies.e_stat : kInf;
  out.insert(out.end(), best->nlp.x.data(), best->nlp.x.data() + best->nlp.x.size());
  return out;
}

// Record layout: ct_mean, estat_mean, inner evaluations, n speeds, then per speed
// feasible, c_T, e_stat, n_p, p_1 … p_np.
std::vector<double> encode(const StructureEvaluation& e) {
  std::vector<double> r{e.ct_mean, e.estat_mean, static_cast<double>(e.inner_evaluations),
                        static_cast<double>(e.ct.size())};
  for (std::size_t s = 0; s < e.ct.size(); ++s) {
    r.insert(r.end(),
             {static_cast<double>(e.feasible[s]), e.ct[s], e.estat[s], static_cast<double>(e.p[s].size())});
    r.insert(r.end(), e.p[s].data(), e.p[s].data() + e.p[s].size());
  }
  return r;
}

StructureEvaluation decode(const Eigen::VectorXd& x, const std::vector<double>& r, std::size_t speeds) {
  auto corrupt = [] { throw std::runtime_error("structure checkpoint: a record does not fit this search"); };
  if (r.size() < 4 || static_cast<std::size_t>(r[3]) != speeds) corrupt();
  StructureEvaluation e;
  e.x = x;
  e.ct_mean = r[0];
  e.estat_mean = r[1];
  e.inner_evaluations = static_cast<int>(r[2]);
  std::size_t k = 4;
  for (std::size_t s = 0; s < speeds; ++s) {
    if (k + 4 > r.size()) corrupt();
    e.feasible.push_back(r[k] != 0.0 ? 1 : 0);
    e.ct.push_back(r[k + 1]);
    e.estat.push_back(r[k + 2]);
    const auto np = static_cast<std::size_t>(r[k + 3]);
    k += 4;
    if (k + np > r.size()) corrupt();
    e.p.emplace_back(Eigen::Map<const Eigen::VectorXd>(r.data() + k, static_cast<Eigen::Index>(np)));
    k += np;
  }
  e.from_checkpoint = true;
  return e;
}

std::string point_key(const std::string& case_id, const std::string& method, const Eigen::VectorXd& x) {
  std::string key = case_id + ' ' + method;
  for (Eigen::Index j = 0; j < x.size(); ++j) key += ' ' + detail::hex_double(x(j));
  return key;
}

// The outer objective of one case and method: evaluations with seeds from the incumbent.
class CaseObjective {
 public:
  CaseObjective(const StructureSearchOptions& o, const StructureTopology& t, const StructureCase& c,
                const Baseline& base, std::string method, detail::StructureCheckpoint* checkpoint,
                const StructureTaskRunner& runner)
      : o_(o),
        t_(t),
        c_(c),
        base_(base),
        method_(std::move(method)),
        checkpoint_(checkpoint),
        runner_(runner) {
    seeds_ = base.p;
    costs_ = base.cost;
  }

  std::vector<double> operator()(const std::vector<Eigen::VectorXd>& points) {
    const std::size_t ns = o_.speeds.size();
    std::vector<double> values(points.size());
    std::vector<std::size_t> pending;
    std::vector<StructureEvaluation> evals(points.size());
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::string key = point_key(c_.id(), method_, points[k]);
      const auto it = memory_.find(key);
      if (it != memory_.end()) {
        evals[k] = it->second;
      } else if (const std::vector<double>* rec = checkpoint_ ? checkpoint_->find(key) : nullptr) {
        evals[k] = decode(points[k], *rec, ns);
        ++resumed_;
      } else {
        pending.push_back(k);
      }
    }
    if (!pending.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto seeds = seeds_;
      std::vector<double> cost(pending.size() * ns);
      for (std::size_t task = 0; task < cost.size(); ++task) cost[task] = costs_[task % ns];
      const auto results = runner_(
          static_cast<long>(pending.size() * ns),
          [&](long task) {
            const std::size_t k = pending[static_cast<std::size_t>(task) / ns],
                              s = static_cast<std::size_t>(task) % ns;
            const CouplingSet set = t_.coupling_set(t_.parameters(points[k], t_.paper), c_.joint_damping);
            return inner_solve(o_, set, o_.speeds[s], seeds[s], base_.p[s]);
          },
          cost);
      for (std::size_t j = 0; j < pending.size(); ++j) {
        StructureEvaluation& e = evals[pending[j]];
        e.x = points[pending[j]];
        double ct = 0, es = 0;
        for (std::size_t s = 0; s < ns; ++s) {
          const std::vector<double>& r = results[j * ns + s];
          if (r.size() < 4) throw std::runtime_error("structure search: an inner solve returned no result");
          e.feasible.push_back(r[0] != 0.0 ? 1 : 0);
          e.ct.push_back(r[1]);
          e.estat.push_back(r[2]);
          e.inner_evaluations += static_cast<int>(r[3]);
          e.cost.push_back(std::max(1.0, r[3]));
          e.p.emplace_back(
              Eigen::Map<const Eigen::VectorXd>(r.data() + 4, static_cast<Eigen::Index>(r.size() - 4)));
          ct += r[1];
          es += r[2];
        }
        e.ct_mean = std::isfinite(ct) ? ct / static_cast<double>(ns) : kInf;
        e.estat_mean = std::isfinite(es) ? es / static_cast<double>(ns) : kInf;
        if (checkpoint_) checkpoint_->append(point_key(c_.id(), method_, e.x), encode(e));
      }
      if (count_ == 0)
        start_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      StructureEvaluation& e = evals[k];
      values[k] = e.ct_mean;
      memory_[point_key(c_.id(), method_, e.x)] = e;
      ++count_;
      if (e.ct_mean < best_) {  // the incumbent: strictly better only (ties keep the earlier)
        best_ = e.ct_mean;
        best_key_ = point_key(c_.id(), method_, e.x);
        for (std::size_t s = 0; s < ns; ++s)
          if (e.feasible[s]) seeds_[s] = e.p[s];
        if (e.cost.size() == ns) costs_ = e.cost;  // the next batch starts from these optima
      }
      if (o_.progress)
        o_.progress(c_.id() + " " + method_ + " #" + std::to_string(count_) + ": " +
                    describe_beta(t_, t_.parameters(e.x, t_.paper), " ", "=") + " -> c_T mean " +
                    (std::isfinite(e.ct_mean) ? format_rounded(e.ct_mean, 5) : std::string("(infeasible)")) +
                    " (best " + format_rounded(best_, 5) + (e.from_checkpoint ? ", from checkpoint)" : ")"));
    }
    return values;
  }

  [[nodiscard]] const StructureEvaluation& at(const Eigen::VectorXd& x) const {
    return memory_.at(point_key(c_.id(), method_, x));
  }
  [[nodiscard]] const std::vector<Eigen::VectorXd>& seeds() const { return seeds_; }
  [[nodiscard]] int resumed() const { return resumed_; }
  [[nodiscard]] double start_seconds() const { return start_seconds_; }

 private:
  const StructureSearchOptions& o_;
  const StructureTopology& t_;
  const StructureCase& c_;
  const Baseline& base_;
  std::string method_;
  detail::StructureCheckpoint* checkpoint_;
  const StructureTaskRunner& runner_;
  std::vector<Eigen::VectorXd> seeds_;
  std::vector<double> costs_;  // work estimate per speed (SLSQP evaluations), for load balancing
  std::map<std::string, StructureEvaluation> memory_;
  double best_ = kInf;
  std::string best_key_;
  int count_ = 0, resumed_ = 0;
  double start_seconds_ = 0;
};

StructureOptimum optimum_of(const StructureTopology& t, const analysis::DerivativeFreeResult& r,
                            const CaseObjective& f) {
  StructureOptimum out;
  out.search = r;
  out.beta = t.parameters(r.x, t.paper);
  out.at = f.at(r.x);
  return out;
}

}  // namespace

StructureSearchResult run_structure_search(const StructureSearchOptions& options) {
  const StructureSearchOptions o = with_defaults(options);
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const StructureTaskRunner runner = o.runner ? o.runner : thread_task_runner(o.threads);
  std::unique_ptr<detail::StructureCheckpoint> checkpoint;
  if (!o.checkpoint.empty())
    checkpoint =
        std::make_unique<detail::StructureCheckpoint>(o.checkpoint, identity_hash(o), o.checkpoint_writer);
  std::map<double, Baseline> baselines;
  StructureSearchResult result;
  for (const StructureCase& c : o.cases) {
    const StructureTopology& t = find_topology(c.topology);
    if (!baselines.count(c.joint_damping)) {
      if (o.progress)
        o.progress("uncoupled robot at d_J = " + format_rounded(c.joint_damping, 3) + " (the first seeds)");
      baselines[c.joint_damping] = compute_baseline(o, c.joint_damping);
    }
    const Baseline& base = baselines.at(c.joint_damping);
    if (!std::isfinite(base.ct_mean))
      throw std::runtime_error(
          "structure search: the uncoupled robot has no feasible gait at every speed (d_J = " +
          format_rounded(c.joint_damping, 3) + "); no seeds for " + c.id());
    StructureCaseResult cr;
    cr.c = c;
    cr.baseline_ct_mean = base.ct_mean;
    // The neutral start: a soft spring (500 N m/rad), linear, i = 0.5, relaxed on average.
    CouplingParameters start = t.paper;
    start.stiffness = 500.0;
    start.exponent = 1.0;
    start.ratio = 0.5;
    start.resting_angle = neutral_resting_angle(t, base, start.ratio);
    cr.start = t.coordinates(start);
    analysis::DerivativeFreeOptions d;
    t.bounds(start.resting_angle, d.lower, d.upper);
    d.initial_step = o.initial_step;
    d.mesh_tolerance = o.mesh_tolerance;
    d.xtol_abs = o.mesh_tolerance;
    d.max_evaluations = o.max_evaluations;
    CaseObjective pattern(o, t, c, base, "pattern", checkpoint.get(), runner);
    const auto ps = analysis::pattern_search(std::ref(pattern), cr.start, d);
    cr.pattern = optimum_of(t, ps, pattern);
    cr.resumed += pattern.resumed();
    cr.start_seconds = pattern.start_seconds();
    for (const std::string& id : o.nlopt_cases) {
      if (id != c.id()) continue;
      const std::string method = o.nlopt_method == analysis::NloptMethod::kBobyqa ? "bobyqa" : "sbplx";
      CaseObjective nl(o, t, c, base, method, checkpoint.get(), runner);
      const auto r = analysis::minimize_nlopt(o.nlopt_method, std::ref(nl), cr.start, d);
      cr.nlopt = optimum_of(t, r, nl);
      cr.resumed += nl.resumed();
    }
    result.cases.push_back(std::move(cr));
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace stride::studies
