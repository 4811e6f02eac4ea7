// The "Bauer2016 structure" section of the report: Table 3 and Sec. 4.3 re-evaluated at the β of
// a committed structure search (bauer_structure_study.hpp).
#include "stride/studies/bauer_structure_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "stride/analysis/parallel.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {

using models::bauer::CouplingParameters;
using models::bauer::CouplingSet;

const StructureRecordCase* StructureRecord::find(const std::string& case_id) const {
  for (const auto& c : cases)
    if (c.c.id() == case_id) return &c;
  return nullptr;
}

const BauerConfigurationResult* BauerStructureStudyResult::baseline(double joint_damping) const {
  const std::string id = joint_damping == 0.0 ? "noec" : StructureCase{"noec", joint_damping}.id();
  for (const auto& b : baselines)
    if (b.configuration.id == id) return &b;
  return nullptr;
}

void BauerStructureStudyOptions::validate() const {
  validate_settings();
  if (record.cases.empty())
    throw std::invalid_argument("bauer structure study: the structure record has no cases");
  for (const auto& c : record.cases) {
    find_topology(c.c.topology);
    c.beta.validate();
  }
}

void BauerStructureStudyOptions::validate_settings() const {
  models::bauer::GaitProblemSpec spec;
  spec.degree = degree;
  spec.n_theta = n_theta;
  spec.validate();
  nlp.validate();
  analysis::resolve_threads(threads);
}

namespace {

std::optional<double> saving(const BauerConfigurationResult* base, const BauerConfigurationResult& c) {
  if (!base || !base->ct_mean || !c.ct_mean) return std::nullopt;
  return 1.0 - *c.ct_mean / *base->ct_mean;
}

void add_claims(const BauerStructureStudyOptions& o, BauerStructureStudyResult& r) {
  const std::string sc = o.scenario;
  const std::string res = "n_α = " + std::to_string(o.degree) + ", n_θ = " + std::to_string(o.n_theta);
  const std::string searched = "β from the committed structure search (" + o.record_path +
                               ", n_α = " + std::to_string(o.record.degree) +
                               ", n_θ = " + std::to_string(o.record.n_theta) + ", commit " +
                               o.record.commit.substr(0, 12) + ", " + o.record.date +
                               "), c̄_T recomputed in this run at " + res;
  const BauerConfigurationResult* b0 = r.baseline(0.0);
  r.claims.push_back(make_claim("bauer.table3.noec.ct_mean", sc, "c̄_T without coupling (Table 3, first row)",
                                kTable3UncoupledCt, b0 ? b0->ct_mean : std::nullopt, "", 0.15,
                                "uncoupled optima recomputed in this run at " + res));
  for (const StructureRow& row : r.rows) {
    if (row.record.c.joint_damping != 0.0) continue;
    const StructureTopology& t = *row.topology;
    const std::string id = "bauer.table3." + t.id;
    std::string note = searched + "; β = " + describe_beta(t, row.record.beta) + " after " +
                       std::to_string(row.record.evaluations) + " outer evaluations (" + row.record.status +
                       "); Table 3 row read " + t.reading;
    if (!row.ours.ct_mean) note += "; an inner optimization found no feasible gait at some speed";
    int rescued = 0;
    for (const auto& sp : row.ours.speeds) rescued += sp.start.rfind("uncoupled optimum", 0) == 0 ? 1 : 0;
    if (rescued > 0)
      note += "; " + std::to_string(rescued) +
              " speed(s) re-solved from the uncoupled optimum (the warm-start chain failed)";
    r.claims.push_back(make_claim(id + ".ct_mean", sc, "c̄_T with " + t.label + " (Table 3)", t.paper_ct_mean,
                                  row.ours.ct_mean, "", 0.15, note));
    r.claims.push_back(make_claim(id + ".saving", sc, "saving Δc̄_T/c̄_T0 of " + t.label + " (Table 3)",
                                  t.paper_saving, saving(b0, row.ours), "", 0.05,
                                  "1 − c̄_T/c̄_T0, both recomputed in this run at " + res));
    if (row.paper) {
      r.claims.push_back(make_claim(
          id + ".ct_mean_paper_beta", sc, "c̄_T of our inner loop at Table 3's β of " + t.label,
          t.paper_ct_mean, row.paper->ct_mean, "", 0.15,
          "Table 3's β (" + describe_beta(t, t.paper) + ") in this run's inner loop at " + res +
              (row.paper->ct_mean && row.ours.ct_mean
                   ? "; ours/paper β: " + format_rounded(*row.ours.ct_mean / *row.paper->ct_mean, 4)
                   : std::string())));
    }
    for (const StructureParameter p : t.free) {
      const double paper = parameter_value(p, t.paper), ours = parameter_value(p, row.record.beta);
      // Resting angles are compared on an absolute scale of 1 rad (their values lie near 0 or π).
      const bool angle = p == StructureParameter::kRestingAngle;
      r.claims.push_back(make_claim(
          id + "." + to_string(p), sc, to_string(p) + " of " + t.label + " (Table 3)", paper, ours,
          p == StructureParameter::kStiffness ? "N m/rad^ν"
          : angle                             ? "rad"
                                              : "",
          angle ? 0.1 / std::abs(paper) : 0.2,
          "the structure search's optimum (" + o.record_path + ")" + (angle ? "; tolerance 0.1 rad" : "")));
    }
  }
  if (r.pair && r.triple) {
    std::optional<double> gain;
    if (r.pair->ct_mean && r.triple->ct_mean) gain = 1.0 - *r.triple->ct_mean / *r.pair->ct_mean;
    r.claims.push_back(bound_claim(
        "bauer.table3.combination_gain", sc,
        "Sec. 4.2: adding the thigh coupling lt_lt to ls_ls + lt1_ls2 lowers c̄_T by less than 2 %", gain,
        0.02, "",
        "each coupling at its own optimum β (not re-optimized together); c̄_T(ls_ls + lt1_ls2) = " +
            (r.pair->ct_mean ? format_rounded(*r.pair->ct_mean, 5) : std::string("—")) + ", with lt_lt " +
            (r.triple->ct_mean ? format_rounded(*r.triple->ct_mean, 5) : std::string("—"))));
  }
  // Sec. 4.2, eqs. (82)-(84): with i = 0 the shank couplings reduce to the thigh coupling (ls_ls
  // exactly, lt1_ls2 with φ0 = 0 as two springs of k/2), so their optima can be no worse than
  // lt_lt's: the thigh coupling adds nothing beyond them.
  const StructureRow* rows[3] = {nullptr, nullptr, nullptr};
  for (const StructureRow& row : r.rows) {
    if (row.record.c.joint_damping != 0.0) continue;
    if (row.record.c.topology == "lt_lt_lin") rows[0] = &row;
    if (row.record.c.topology == "ls_ls_lin") rows[1] = &row;
    if (row.record.c.topology == "lt1_ls2_lin") rows[2] = &row;
  }
  if (rows[0] && rows[1] && rows[2]) {
    std::optional<double> excess;
    if (rows[0]->ours.ct_mean && rows[1]->ours.ct_mean && rows[2]->ours.ct_mean)
      excess = std::min(*rows[1]->ours.ct_mean, *rows[2]->ours.ct_mean) / *rows[0]->ours.ct_mean - 1.0;
    r.claims.push_back(bound_claim(
        "bauer.table3.thigh_subsumed", sc,
        "Sec. 4.2: the best shank coupling (ls_ls or lt1_ls2, which contain lt_lt at i = 0) beats lt_lt: "
        "min c̄_T / c̄_T(lt_lt) − 1 < 0",
        excess, 0.0, "",
        "linear rows at our β, recomputed at " + res +
            "; the torque identities at i = 0 are tested "
            "(bauer_structure_test.cpp)"));
  }
  // Sec. 4.3: ls_ls re-optimized with d_J = 8 N m s/rad.
  const StructureRow* damped = nullptr;
  const StructureRow* undamped = nullptr;
  for (const StructureRow& row : r.rows) {
    if (row.record.c.topology != "ls_ls_lin") continue;
    (row.record.c.joint_damping > 0 ? damped : undamped) = &row;
  }
  if (damped) {
    const BauerConfigurationResult* b8 = r.baseline(damped->record.c.joint_damping);
    const std::string note =
        searched + "; β with damping = " + describe_beta(*damped->topology, damped->record.beta);
    r.claims.push_back(
        make_claim("bauer.damping.ct_saving", sc,
                   "mean saving of c̄_T by ls_ls with joint damping d_J = 8 N m s/rad (Sec. 4.3)", 0.470,
                   saving(b8, damped->ours), "", 0.1, note));
    std::optional<double> es;
    if (b8 && b8->estat_mean && damped->ours.estat_mean)
      es = 1.0 - *damped->ours.estat_mean / *b8->estat_mean;
    r.claims.push_back(make_claim("bauer.damping.estat_saving", sc,
                                  "mean saving of ē_stat by ls_ls with d_J = 8 N m s/rad (Sec. 4.3)", 0.815,
                                  es, "", 0.1, note));
    std::optional<double> ratio;
    if (undamped && b0 && b8 && b0->ct_mean && b8->ct_mean && undamped->ours.ct_mean && damped->ours.ct_mean)
      ratio = (*b8->ct_mean - *damped->ours.ct_mean) / (*b0->ct_mean - *undamped->ours.ct_mean);
    r.claims.push_back(make_claim(
        "bauer.damping.abs_saving_ratio", sc,
        "absolute saving Δc̄_T with d_J = 8 over the one without damping (Figs. 23–24: about the same)", 1.0,
        ratio, "", 0.2,
        "the paper states 'depends only weakly on the joint damping'; read as a ratio of 1 ± 0.2"));
  }
}

// A coupled robot's chain starts from the uncoupled test gait at 1.0 m/s; where a stiff coupling
// leaves a speed (or the whole chain) without a feasible gait, re-solve that speed from the
// uncoupled optimum at the same speed and joint damping, and recompute the means.
void rescue_from_baseline(const BauerStudyOptions& b, BauerStudyResult& all) {
  std::vector<std::pair<std::size_t, std::size_t>> failed;
  for (std::size_t c = 0; c < all.configurations.size(); ++c) {
    const auto& cfg = all.configurations[c];
    if (cfg.configuration.id.rfind("noec", 0) == 0) continue;
    for (std::size_t k = 0; k < cfg.speeds.size(); ++k)
      if (!cfg.speeds[k].feasible) failed.emplace_back(c, k);
  }
  const auto biped = std::make_shared<const models::multibody::FiveLinkBiped>();
  analysis::parallel_for(static_cast<long>(failed.size()), b.threads, [&](long task, int) {
    auto& cfg = all.configurations[failed[static_cast<std::size_t>(task)].first];
    BauerSpeedResult& s = cfg.speeds[failed[static_cast<std::size_t>(task)].second];
    const double damping = cfg.configuration.couplings.joint_damping;
    const BauerConfigurationResult* base =
        all.find(damping == 0.0 ? "noec" : StructureCase{"noec", damping}.id());
    const BauerSpeedResult* seed = base ? base->at(s.speed) : nullptr;
    if (!seed || !seed->feasible) return;
    models::bauer::GaitProblemSpec spec;
    spec.biped = biped;
    spec.couplings = cfg.configuration.couplings;
    spec.degree = b.degree;
    spec.n_theta = b.n_theta;
    spec.target_speed = s.speed;
    const models::bauer::GaitProblem problem(spec);
    BauerGaitSolve r = optimize_bauer_gait(problem, problem.parameters(seed->gait.gait), b.nlp);
    ++s.solves;
    if (!r.feasible) return;
    s.nlp = std::move(r.nlp);
    s.gait = std::move(r.gait);
    s.feasible = true;
    s.start = "uncoupled optimum at this speed (the chain found no feasible gait)";
  });
  for (auto& cfg : all.configurations) {
    double ct = 0, es = 0;
    bool ok = !cfg.speeds.empty();
    for (const auto& s : cfg.speeds) {
      ok = ok && s.feasible;
      ct += s.gait.energies.c_t;
      es += s.gait.energies.e_stat;
    }
    cfg.ct_mean = ok ? std::optional<double>(ct / static_cast<double>(cfg.speeds.size())) : std::nullopt;
    cfg.estat_mean = ok ? std::optional<double>(es / static_cast<double>(cfg.speeds.size())) : std::nullopt;
  }
}

}  // namespace

BauerStructureStudyResult run_bauer_structure_study(const BauerStructureStudyOptions& o) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  BauerStudyOptions b;
  b.scenario = o.scenario;
  b.degree = o.degree;
  b.n_theta = o.n_theta;
  b.nlp = o.nlp;
  b.verify = false;
  b.threads = o.threads;
  b.speeds.clear();
  for (int k = 0; k < 10; ++k) b.speeds.push_back(0.4 + 0.2 * k);
  b.configurations.clear();
  // Baselines at every damping of the record, then ours and the paper's β per case.
  std::vector<double> dampings{0.0};
  for (const auto& c : o.record.cases)
    if (std::find(dampings.begin(), dampings.end(), c.c.joint_damping) == dampings.end())
      dampings.push_back(c.c.joint_damping);
  for (const double d : dampings) {
    BauerConfiguration c{d == 0.0 ? "noec" : StructureCase{"noec", d}.id(), "without coupling", {}};
    c.couplings.joint_damping = d;
    b.configurations.push_back(c);
  }
  for (const auto& rc : o.record.cases) {
    const StructureTopology& t = find_topology(rc.c.topology);
    b.configurations.push_back(
        {rc.c.id(), t.label + " at our β", t.coupling_set(rc.beta, rc.c.joint_damping)});
    if (o.paper_beta && rc.c.joint_damping == 0.0)
      b.configurations.push_back(
          {rc.c.id() + ".paper", t.label + " at Table 3's β", t.coupling_set(t.paper)});
  }
  const StructureRecordCase* lsls = o.record.find("ls_ls_lin");
  const StructureRecordCase* cross = o.record.find("lt1_ls2_lin");
  const StructureRecordCase* thighs = o.record.find("lt_lt_lin");
  const bool combination = o.combination && lsls && cross && thighs;
  if (combination) {
    CouplingSet pair = find_topology("ls_ls_lin").coupling_set(lsls->beta);
    pair.couplings.push_back(find_topology("lt1_ls2_lin").coupling_set(cross->beta).couplings.front());
    CouplingSet triple = pair;
    triple.couplings.push_back(find_topology("lt_lt_lin").coupling_set(thighs->beta).couplings.front());
    b.configurations.push_back({"pair", "ls_ls + lt1_ls2 (each at our β)", pair});
    b.configurations.push_back({"triple", "ls_ls + lt1_ls2 + lt_lt (each at our β)", triple});
  }
  BauerStudyResult all = run_bauer_study(b);
  rescue_from_baseline(b, all);
  BauerStructureStudyResult r;
  auto take = [&all](const std::string& id) -> BauerConfigurationResult {
    const BauerConfigurationResult* c = all.find(id);
    if (!c) throw std::logic_error("bauer structure study: configuration " + id + " missing");
    return *c;
  };
  for (const double d : dampings)
    r.baselines.push_back(take(d == 0.0 ? "noec" : StructureCase{"noec", d}.id()));
  for (const auto& rc : o.record.cases) {
    StructureRow row;
    row.record = rc;
    row.topology = &find_topology(rc.c.topology);
    row.ours = take(rc.c.id());
    if (o.paper_beta && rc.c.joint_damping == 0.0) row.paper = take(rc.c.id() + ".paper");
    r.rows.push_back(std::move(row));
  }
  if (combination) {
    r.pair = take("pair");
    r.triple = take("triple");
  }
  add_claims(o, r);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace stride::studies
