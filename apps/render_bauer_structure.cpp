// Renders the Bauer2016 structure section (studies/bauer_structure_study.hpp): Table 3 side by
// side, the NLopt comparison, the Sec. 4.2 combination, joint damping (Figs. 23–24), and the
// figure's data (scripts/plot_bauer_structure.py). No physics.
#include <sstream>

#include "stride/studies/text.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

using studies::format_optional;
using studies::format_rounded;

std::optional<double> finite(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

nlohmann::json ct_series(const studies::BauerConfigurationResult& c) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : c.speeds)
    a.push_back(json_number(s.feasible ? std::optional<double>(s.gait.energies.c_t) : std::nullopt));
  return a;
}

nlohmann::json figure_data(const studies::BauerStructureStudyResult& r) {
  nlohmann::json j;
  j["title"] = "Bauer2016 structure: elastic coupling topologies (Table 3) and joint damping (Sec. 4.3)";
  j["speeds"] = nlohmann::json::array();
  if (!r.baselines.empty())
    for (const auto& s : r.baselines.front().speeds) j["speeds"].push_back(s.speed);
  j["baselines"] = nlohmann::json::array();
  for (const auto& b : r.baselines)
    j["baselines"].push_back({{"id", b.configuration.id}, {"ct", ct_series(b)}});
  j["rows"] = nlohmann::json::array();
  for (const auto& row : r.rows) {
    nlohmann::json rj{{"id", row.record.c.id()},
                      {"label", row.topology->label},
                      {"joint_damping", row.record.c.joint_damping},
                      {"ct", ct_series(row.ours)},
                      {"ct_mean", json_number(row.ours.ct_mean)},
                      {"paper_ct_mean", row.topology->paper_ct_mean}};
    if (row.paper) rj["ct_paper_beta"] = ct_series(*row.paper);
    j["rows"].push_back(rj);
  }
  return j;
}

}  // namespace

StudyOutput render_bauer_structure_study(const StudyContext& ctx,
                                         const studies::BauerStructureStudyOptions& o,
                                         const studies::BauerStructureStudyResult& r) {
  StudyOutput out =
      study_output_with_figure(ctx, r.claims, "_structure", "plot_bauer_structure.py", figure_data(r));
  const auto& rec = o.record;
  std::ostringstream md;
  md << "#### Bauer2016 structure: coupling topologies (Table 3) and joint damping (Sec. 4.3)\n\n";
  md << "**Provenance.** The coupling parameters β were found by the structure search (Sec. 3.2: pattern "
        "search over β, each evaluation the 10 inner trajectory optimizations at 0.4 … 2.2 m/s) and are READ "
        "from the committed result file `"
     << o.record_path << "`, made by `" << rec.command << "` at commit `" << rec.commit << "` on " << rec.date
     << " at n_α = " << rec.degree << ", n_θ = " << rec.n_theta << " (inner SLSQP at most "
     << rec.inner_evaluations << " evaluations, mesh tolerance " << format_rounded(rec.mesh_tolerance, 3)
     << "). RECOMPUTED in this run: every c̄_T below except the column \"c̄_T at search\" — the inner loop "
        "(SLSQP chains from the test gait, as the Sec. 4.1 study) at our β and at Table 3's β, at n_α = "
     << o.degree << ", n_θ = " << o.n_theta << ". The run that wrote the file took "
     << format_rounded(rec.seconds / 60.0, 3) << " min"
     << (rec.resumed > 0
             ? " after resuming " + std::to_string(rec.resumed) + " evaluations from its checkpoint"
             : std::string())
     << "; rerun the search with `stride bauer-structure`.\n\n";
  md << "| row | Table 3 β | our β | outer evals (status) | c̄_T paper | c̄_T at search | c̄_T ours | c̄_T at "
        "Table 3's β | saving paper | saving ours |\n|---|---|---|---|---|---|---|---|---|---|\n";
  const auto* b0 = r.baseline(0.0);
  md << "| without coupling | — | — | — | " << format_rounded(studies::kTable3UncoupledCt, 4) << " | — | "
     << format_optional(b0 ? b0->ct_mean : std::nullopt, 5) << " | — | — | — |\n";
  for (const auto& row : r.rows) {
    const auto& t = *row.topology;
    const auto* base = r.baseline(row.record.c.joint_damping);
    std::optional<double> sv;
    if (base && base->ct_mean && row.ours.ct_mean) sv = 1.0 - *row.ours.ct_mean / *base->ct_mean;
    const bool damped = row.record.c.joint_damping != 0.0;
    md << "| " << t.label
       << (damped ? ", d_J = " + format_rounded(row.record.c.joint_damping, 3) : std::string()) << " | "
       << (damped ? std::string("—") : studies::describe_beta(t, t.paper, ", ", " ")) << " | "
       << studies::describe_beta(t, row.record.beta, ", ", " ") << " | " << row.record.evaluations << " ("
       << row.record.status << ") | " << (damped ? std::string("—") : format_rounded(t.paper_ct_mean, 4))
       << " | " << format_optional(finite(row.record.ct_mean), 5) << " | "
       << format_optional(row.ours.ct_mean, 5) << " | "
       << format_optional(row.paper ? row.paper->ct_mean : std::nullopt, 5) << " | "
       << (damped ? std::string("—") : format_rounded(100 * t.paper_saving, 3) + " %") << " | "
       << (sv ? format_rounded(100 * *sv, 3) + " %" : std::string("—")) << " |\n";
  }
  md << "\nHow each garbled row of the text copy of Table 3 was read:\n\n";
  for (const auto& row : r.rows)
    if (row.record.c.joint_damping == 0.0)
      md << "- " << row.topology->id << ": " << row.topology->reading << "\n";
  md << "\n**Pattern search against NLopt** (same objective, box, start and seeds rule):\n\n"
        "| case | method | β | c̄_T at search | evaluations | status |\n|---|---|---|---|---|---|\n";
  for (const auto& row : r.rows) {
    if (!row.record.nlopt_beta) continue;
    md << "| " << row.record.c.id() << " | pattern search | "
       << studies::describe_beta(*row.topology, row.record.beta, ", ", " ") << " | "
       << format_optional(finite(row.record.ct_mean), 5) << " | " << row.record.evaluations << " | "
       << row.record.status << " |\n";
    md << "| " << row.record.c.id() << " | " << row.record.nlopt_method << " | "
       << studies::describe_beta(*row.topology, *row.record.nlopt_beta, ", ", " ") << " | "
       << format_optional(finite(row.record.nlopt_ct_mean), 5) << " | " << row.record.nlopt_evaluations
       << " | " << row.record.nlopt_status << " |\n";
  }
  if (r.pair && r.triple)
    md << "\n**Sec. 4.2 combination.** ls_ls + lt1_ls2: c̄_T = " << format_optional(r.pair->ct_mean, 5)
       << "; with lt_lt as well: " << format_optional(r.triple->ct_mean, 5)
       << " (each coupling at its own optimum; the paper optimized combinations jointly and found no "
          "improvement).\n";
  const auto* b8 = r.baselines.size() > 1 ? &r.baselines[1] : nullptr;
  if (b8) {
    md << "\n**Joint damping** (Sec. 4.3, d_J = "
       << format_rounded(b8->configuration.couplings.joint_damping, 3)
       << " N m s/rad; Figs. 23–24): per speed, the absolute saving Δc_T = c_T0 − c_T and the relative "
          "saving, without and with damping (ls_ls at its β for each damping).\n\n"
          "| v̄ [m/s] | Δc_T | Δc_T with d_J | Δc_T/c_T0 | Δc_T/c_T0 with d_J |\n|---|---|---|---|---|\n";
    const studies::StructureRow* u = nullptr;
    const studies::StructureRow* d = nullptr;
    for (const auto& row : r.rows)
      if (row.record.c.topology == "ls_ls_lin") (row.record.c.joint_damping > 0 ? d : u) = &row;
    if (u && d && b0) {
      for (std::size_t k = 0; k < b0->speeds.size(); ++k) {
        auto cell = [](const studies::BauerConfigurationResult& base,
                       const studies::BauerConfigurationResult& c, std::size_t i,
                       bool relative) -> std::optional<double> {
          if (i >= base.speeds.size() || i >= c.speeds.size() || !base.speeds[i].feasible ||
              !c.speeds[i].feasible)
            return std::nullopt;
          const double c0 = base.speeds[i].gait.energies.c_t, c1 = c.speeds[i].gait.energies.c_t;
          return relative ? (c0 - c1) / c0 : c0 - c1;
        };
        md << "| " << format_rounded(b0->speeds[k].speed, 3) << " | "
           << format_optional(cell(*b0, u->ours, k, false), 4) << " | "
           << format_optional(cell(*b8, d->ours, k, false), 4) << " | "
           << format_optional(cell(*b0, u->ours, k, true), 3) << " | "
           << format_optional(cell(*b8, d->ours, k, true), 3) << " |\n";
      }
    }
  }
  md << "\n- data `" << out.figure_base << ".json`\n\n";
  md << figure_markdown(out,
                        "Bauer2016 structure: c_T over speed per coupling topology (Figs. 19–22) and the "
                        "savings with and without joint damping (Figs. 23–24)");
  out.markdown = md.str();
  const auto* lsls = [&]() -> const studies::StructureRow* {
    for (const auto& row : r.rows)
      if (row.record.c.id() == "ls_ls_lin") return &row;
    return nullptr;
  }();
  out.summary = "ls_ls c̄_T " + format_optional(lsls ? lsls->ours.ct_mean : std::nullopt, 4) +
                " (paper 0.01302), " + std::to_string(r.rows.size()) + " rows";
  return out;
}

}  // namespace stride::cli
