#include "study.hpp"

#include <algorithm>
#include <exception>
#include <fstream>

#include "error.hpp"
#include "python_script.hpp"
#include "stride/studies/text.hpp"

namespace stride::cli {

const std::vector<StudyInfo>& study_registry() {
  static const std::vector<StudyInfo> registry = [] {
    std::vector<StudyInfo> r{bauer_study_info(), bauer_structure_study_info(), farrell_study_info(),
                             hzd_study_info(), visser_study_info()};
    std::sort(r.begin(), r.end(), [](const StudyInfo& a, const StudyInfo& b) { return a.name < b.name; });
    return r;
  }();
  return registry;
}

const StudyInfo* find_study(std::string_view name) {
  for (const StudyInfo& s : study_registry())
    if (s.name == name) return &s;
  return nullptr;
}

std::string known_studies() {
  std::string known;
  for (const StudyInfo& s : study_registry()) known += (known.empty() ? "" : ", ") + s.name;
  return known;
}

nlohmann::json json_number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json();
}
nlohmann::json json_number(std::optional<double> value) {
  return value ? json_number(*value) : nlohmann::json();
}

nlohmann::json json_vector(const hybrid::Vector& values) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < values.size(); ++i) a.push_back(json_number(values[i]));
  return a;
}

nlohmann::json json_vector(const std::vector<double>& values) {
  nlohmann::json a = nlohmann::json::array();
  for (const double v : values) a.push_back(json_number(v));
  return a;
}

nlohmann::json slice_json(const studies::Slice& s) {
  static const char* kClass[] = {"converged",      "fell",          "no_return",  "zeno",
                                 "solver_failure", "not_converged", "off_section"};
  nlohmann::json j;
  j["height_star"] = s.height_star;
  j["speed_star"] = s.speed_star;
  std::vector<double> h, v;
  std::vector<std::string> cls;
  for (Eigen::Index i = 0; i < s.result.points.rows(); ++i) {
    h.push_back(s.result.points(i, 0));
    v.push_back(s.result.points(i, 1) / s.hip_mass);
    cls.emplace_back(kClass[static_cast<int>(s.result.samples[static_cast<std::size_t>(i)].result)]);
  }
  j["height"] = json_vector(h);
  j["speed"] = json_vector(v);
  j["outcome"] = cls;
  return j;
}

std::string solver_uses_text(const std::vector<studies::SolverUse>& uses) {
  std::string text;
  for (const auto& u : uses)
    text += (text.empty() ? "" : "; ") + u.purpose + " rtol " + studies::format_rounded(u.rtol, 3) +
            ", atol " + studies::format_rounded(u.atol, 3) +
            (u.overridden ? " (study option)" : " (the scenario's [solver])");
  return text.empty() ? "—" : text;
}

std::string render_study_figure(const StudyContext& context, const StudyOutput& out) {
  const std::filesystem::path json = context.out_dir / (out.figure_base + ".json");
  const std::filesystem::path png = context.out_dir / (out.figure_base + ".png");
  std::error_code ec;
  std::filesystem::remove(png, ec);
  {
    std::ofstream f(json, std::ios::binary | std::ios::trunc);
    f << out.figure_data.dump(1) << "\n";
    if (!f) return "cannot write " + json.string();
  }
  return run_python_script(context.python, context.scripts_dir / out.figure_script,
                           {json.string(), png.string()});
}

std::string figure_markdown(const StudyOutput& out, const std::string& caption) {
  if (!out.figure_note.empty()) return "Figure skipped: " + out.figure_note + "\n\n";
  return "![" + caption + "](" + out.figure_base + ".png)\n\n";
}

StudyOutput study_output_with_figure(const StudyContext& ctx, std::vector<ClaimResult> claims,
                                     const std::string& suffix, std::string script, nlohmann::json data) {
  StudyOutput out;
  out.claims = std::move(claims);
  out.figure_script = std::move(script);
  out.figure_base = ctx.run.scenario.name + suffix;
  out.figure_data = std::move(data);
  out.figure_note = render_study_figure(ctx, out);
  return out;
}

StudyOutput run_study(const StudyContext& context) {
  const Scenario& scenario = context.run.scenario;
  const StudyInfo* info = scenario.study ? find_study(scenario.study->name) : nullptr;
  StudyOutput out;
  if (!info) {
    out.error = "the scenario has no known [study]";
  } else {
    try {
      out = info->run(context, scenario.study->options);
    } catch (const std::exception& e) {
      out = StudyOutput{};
      out.error = e.what();
    }
  }
  if (!out.error.empty()) {
    out.markdown = "#### Study `" + (info ? info->name : std::string("?")) + "` failed\n\n`" +
                   one_line(out.error) + "`\n\n";
  }
  return out;
}

}  // namespace stride::cli
