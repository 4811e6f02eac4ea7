#pragma once
/// \file study.hpp
/// Paper studies in `stride report`. A scenario asks for one with a [study] table (name = "..."
/// plus the study's options); the study itself lives in Stride::studies (options in, result out)
/// and this layer only reads its options from the scenario, calls it, and renders the result:
/// a Markdown section, claims, and one figure drawn from a JSON data file by a matplotlib script
/// (the same path for every study: render_study_figure).

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "claims.hpp"
#include "run.hpp"
#include "stride/models/parameters.hpp"
#include "stride/studies/bauer_structure_study.hpp"
#include "stride/studies/bauer_study.hpp"
#include "stride/studies/farrell_study.hpp"
#include "stride/studies/hzd_study.hpp"
#include "stride/studies/solver.hpp"
#include "stride/studies/text.hpp"
#include "stride/studies/visser_study.hpp"

namespace stride::cli {

/// What a study hands back to the report.
struct StudyOutput {
  std::string markdown;             ///< the section, starting with a "####" heading
  std::vector<ClaimResult> claims;  ///< in claims.json after the registry's claims
  std::string error;                ///< non-empty: the study failed (the section says why)
  std::string summary;              ///< one line for the progress output
  nlohmann::json figure_data;       ///< written to <figure_base>.json
  std::string figure_base;          ///< file name stem of the figure's data and PNG
  std::string figure_script;        ///< scripts/<figure_script> <base>.json <base>.png
  std::string figure_note;          ///< "" when the figure was rendered, else why not
};

/// Where a study may write its files.
struct StudyContext {
  const RunRecord& run;               ///< the scenario and its simulation
  std::filesystem::path out_dir;      ///< the report directory
  std::filesystem::path python;       ///< interpreter for figure scripts
  std::filesystem::path scripts_dir;  ///< scripts/ of the data directory
};

/// A registered study.
struct StudyInfo {
  std::string name;
  std::string description;
  std::string models;                                   ///< which models it applies to, for messages
  std::function<bool(std::string_view model)> accepts;  ///< true for the models it applies to
  models::ParameterSet defaults;                        ///< every option with its default
  std::vector<models::FieldInfo> fields;                ///< the options as declared (for listings)
  /// Checks option values when the scenario is loaded; throws std::invalid_argument naming the option.
  std::function<void(const models::ParameterSet& options)> validate;
  /// Runs the study and renders it; exceptions are caught by `run_study` and reported.
  std::function<StudyOutput(const StudyContext& context, const models::ParameterSet& options)> run;
};

/// All studies, sorted by name.
const std::vector<StudyInfo>& study_registry();
/// The study called `name`, or nullptr.
const StudyInfo* find_study(std::string_view name);
/// The known study names, comma separated.
std::string known_studies();

/// Writes `out.figure_data` to <out_dir>/<figure_base>.json and runs scripts/<figure_script> on it
/// to make <figure_base>.png (an old PNG is removed first). Returns "" on success, else why the
/// figure was skipped.
std::string render_study_figure(const StudyContext& context, const StudyOutput& out);
/// The Markdown image line of the figure, or "Figure skipped: <note>".
std::string figure_markdown(const StudyOutput& out, const std::string& caption);
/// A study's output with its claims and its figure (data written, script run): the common start
/// of every renderer. The figure's files are <scenario name><suffix>.json / .png.
StudyOutput study_output_with_figure(const StudyContext& ctx, std::vector<ClaimResult> claims,
                                     const std::string& suffix, std::string script, nlohmann::json data);

/// JSON helpers of the figure data: non-finite numbers and empty optionals become null.
nlohmann::json json_number(double value);
nlohmann::json json_number(std::optional<double> value);
nlohmann::json json_vector(const hybrid::Vector& values);
nlohmann::json json_vector(const std::vector<double>& values);
/// A basin slice as {height_star, speed_star, height[], speed[], outcome[]}.
nlohmann::json slice_json(const studies::Slice& slice);
/// Floquet multipliers as "a, b±ci, ..." (imaginary parts above 1e-12 shown).
inline std::string multipliers_list(const Eigen::VectorXcd& v) { return studies::complex_list(v, 0, 1e-12); }
/// "orbit: rtol 1e-11, atol 1e-12 (study option); basin: ..." of a study's solver uses.
std::string solver_uses_text(const std::vector<studies::SolverUse>& uses);

/// Runs the scenario's study (it must have one). Never throws for a failing computation: the
/// exception's message becomes `StudyOutput::error` and a section saying so.
StudyOutput run_study(const StudyContext& context);

/// The HZD cross-check study and its renderer (render_hzd.cpp).
StudyInfo hzd_study_info();
StudyInfo bauer_study_info();
StudyInfo farrell_study_info();
/// The Bauer2016 structure section (Table 3, Sec. 4.3) and its renderer (render_bauer_structure.cpp).
StudyInfo bauer_structure_study_info();
StudyOutput render_bauer_structure_study(const StudyContext& ctx,
                                         const studies::BauerStructureStudyOptions& options,
                                         const studies::BauerStructureStudyResult& result);
StudyOutput render_bauer_study(const StudyContext& ctx, const studies::BauerStudyOptions& options,
                               const studies::BauerStudyResult& result);
StudyOutput render_farrell_study(const StudyContext& ctx, const studies::FarrellStudyOptions& options,
                                 const studies::FarrellStudyResult& result);
StudyOutput render_hzd_study(const StudyContext& ctx, const studies::HzdStudyOptions& options,
                             const studies::HzdStudyResult& result);

/// The Visser SLIP / V-SLIP study and its renderers (render_vslip.cpp, render_swing.cpp).
StudyInfo visser_study_info();
StudyOutput render_vslip_study(const StudyContext& ctx, const studies::VslipStudyInput& input,
                               const studies::VisserOptions& options,
                               const studies::VslipStudyResult& result);
StudyOutput render_swing_study(const StudyContext& ctx, const studies::VisserOptions& options,
                               const studies::SwingStudyResult& result);

}  // namespace stride::cli
