#include "stride/studies/claim.hpp"

#include <cmath>

namespace stride::studies {

std::string_view to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::kReproduced:
      return "reproduced";
    case Verdict::kDiffers:
      return "differs";
    case Verdict::kNotComputed:
      return "not-computed";
  }
  return "?";
}

std::optional<double> Claim::relative_difference() const {
  if (!paper || !stride || *paper == 0.0) return std::nullopt;
  return (*stride - *paper) / std::abs(*paper);
}

Claim make_claim(const std::string& id, const std::string& scenario, const std::string& description,
                 std::optional<double> paper, std::optional<double> stride, const std::string& unit,
                 double tolerance, std::string note) {
  Claim c;
  c.id = id;
  c.scenario = scenario;
  c.description = description;
  c.paper = paper;
  c.stride = stride;
  c.unit = unit;
  c.tolerance = tolerance;
  c.note = std::move(note);
  const auto rel = c.relative_difference();
  c.verdict = !stride || !paper                    ? Verdict::kNotComputed
              : rel && std::abs(*rel) <= tolerance ? Verdict::kReproduced
                                                   : Verdict::kDiffers;
  return c;
}

Claim bound_claim(const std::string& id, const std::string& scenario, const std::string& description,
                  std::optional<double> stride, double bound, const std::string& unit, std::string note) {
  Claim c;
  c.id = id;
  c.scenario = scenario;
  c.description = description;
  c.stride = stride;
  c.unit = unit;
  c.tolerance = 0.0;
  c.note = std::move(note);
  c.verdict = !stride ? Verdict::kNotComputed : *stride < bound ? Verdict::kReproduced : Verdict::kDiffers;
  return c;
}

}  // namespace stride::studies
