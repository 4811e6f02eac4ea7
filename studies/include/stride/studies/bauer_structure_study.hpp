#pragma once
/// \file bauer_structure_study.hpp
/// The "Bauer2016 structure" section of `stride report` (Secs. 4.2, 4.3, Table 3, Figs. 19–24):
/// the β of every Table 3 row found by the structure search (a committed result file of
/// `stride bauer-structure`, read by apps/ into a StructureRecord), re-evaluated in this run at
/// the report's resolution — our β and the paper's β in the same inner loop, so that a
/// difference of the outer optimum and a difference of the model can be told apart — plus the
/// uncoupled robot, the Sec. 4.2 combination check and joint damping (Sec. 4.3).
///
/// Claims (tolerances fixed here): bauer.table3.<row>.{ct_mean, saving, ct_mean_paper_beta, <β>},
/// bauer.table3.combination_gain, bauer.damping.{ct_saving, estat_saving, abs_saving_ratio}.

#include <optional>
#include <string>
#include <vector>

#include "stride/studies/bauer_structure.hpp"
#include "stride/studies/bauer_study.hpp"
#include "stride/studies/claim.hpp"

namespace stride::studies {

/// One case of a structure result file.
struct StructureRecordCase {
  StructureCase c;
  models::bauer::CouplingParameters beta;  ///< the pattern search's optimum
  double ct_mean = 0;                      ///< c̄_T there, at the search's resolution
  double baseline_ct_mean = 0;             ///< uncoupled, same resolution and d_J
  int evaluations = 0;
  std::string status;  ///< "converged", "max_evaluations", ...
  double final_mesh = 0;
  std::optional<models::bauer::CouplingParameters> nlopt_beta;  ///< the comparison's optimum
  double nlopt_ct_mean = 0;
  int nlopt_evaluations = 0;
  std::string nlopt_method, nlopt_status;
};

/// A structure result file as the report needs it.
struct StructureRecord {
  std::string command, commit, date;  ///< provenance
  double seconds = 0;                 ///< wall time of the run that wrote the file [s]
  int resumed = 0;                    ///< evaluations it took from its checkpoint
  int degree = 0, n_theta = 0;        ///< the search's resolution
  double mesh_tolerance = 0;
  int inner_evaluations = 0;
  std::vector<StructureRecordCase> cases;
  [[nodiscard]] const StructureRecordCase* find(const std::string& case_id) const;
};

/// Options of run_bauer_structure_study.
struct BauerStructureStudyOptions {
  std::string scenario = "bauer_structure";
  StructureRecord record;   ///< from the result file (apps/)
  std::string record_path;  ///< for the report's provenance line
  int degree = 12;          ///< n_α of this run's re-evaluation
  int n_theta = 201;        ///< n_θ of this run's re-evaluation
  analysis::NlpOptions nlp = BauerStudyOptions::default_nlp();
  bool paper_beta = true;   ///< also evaluate Table 3's β
  bool combination = true;  ///< the Sec. 4.2 combination check
  int threads = 0;
  /// validate_settings() and the record (cases, β). \throws std::invalid_argument.
  void validate() const;
  /// The scalar options only (the scenario's [study] table, before the record is read).
  void validate_settings() const;
};

/// One row of the section: a case at our β (and the paper's β).
struct StructureRow {
  StructureRecordCase record;
  const StructureTopology* topology = nullptr;
  BauerConfigurationResult ours;
  std::optional<BauerConfigurationResult> paper;
};

struct BauerStructureStudyResult {
  std::vector<BauerConfigurationResult> baselines;  ///< uncoupled, per d_J (ids "noec", "noec.dJ8")
  std::vector<StructureRow> rows;
  std::optional<BauerConfigurationResult> pair, triple;  ///< ls_ls + lt1_ls2, + lt_lt (ours)
  std::vector<Claim> claims;
  double seconds = 0;
  [[nodiscard]] const BauerConfigurationResult* baseline(double joint_damping) const;
};

BauerStructureStudyResult run_bauer_structure_study(const BauerStructureStudyOptions& options);

}  // namespace stride::studies
