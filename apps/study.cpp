#include "study.hpp"

#include <algorithm>
#include <exception>

#include "error.hpp"
#include "python_script.hpp"

namespace stride::cli {

const std::vector<StudyInfo>& study_registry() {
  static const std::vector<StudyInfo> registry = [] {
    std::vector<StudyInfo> r{hzd_study_info(), visser_study_info()};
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

std::string render_study_figure(const StudyContext& context, std::string_view script,
                                const std::string& base) {
  const std::filesystem::path png = context.out_dir / (base + ".png");
  std::error_code ec;
  std::filesystem::remove(png, ec);
  return run_python_script(context.python, context.scripts_dir / script,
                           {(context.out_dir / (base + ".json")).string(), png.string()});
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
