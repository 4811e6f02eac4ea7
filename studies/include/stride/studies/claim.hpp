#pragma once
/// \file claim.hpp
/// A checked claim: a quantity computed by Stride from full-model simulation ("stride") against a
/// reference value ("paper": an analytic result or a published number) under a relative
/// tolerance fixed in code before any comparison. Studies return their claims as data; apps/
/// writes them to claims.json and report.md.

#include <optional>
#include <string>
#include <string_view>

namespace stride::studies {

/// Outcome of one claim.
enum class Verdict {
  kReproduced,   ///< within tolerance (or the one-sided condition holds)
  kDiffers,      ///< computed, outside tolerance
  kNotComputed,  ///< the run failed or produced too little to compute the quantity
};

/// "reproduced", "differs", "not-computed".
std::string_view to_string(Verdict verdict);

/// One checked claim, as written to claims.json.
struct Claim {
  std::string id;
  std::string scenario;          ///< the scenario whose run fed the claim
  std::string description;       ///< the quantity, for people
  std::optional<double> paper;   ///< reference value
  std::optional<double> stride;  ///< our value; empty when not computed
  std::string unit;
  double tolerance = 0.0;  ///< relative tolerance fixed in code
  Verdict verdict = Verdict::kNotComputed;
  std::string note;
  /// (stride − paper) / |paper| when both exist and paper ≠ 0.
  [[nodiscard]] std::optional<double> relative_difference() const;
};

/// A claim decided by the relative tolerance: kReproduced when |(stride − paper)/paper| ≤
/// tolerance, kDiffers otherwise, kNotComputed when either value is missing.
Claim make_claim(const std::string& id, const std::string& scenario, const std::string& description,
                 std::optional<double> paper, std::optional<double> stride, const std::string& unit,
                 double tolerance, std::string note);

/// A one-sided claim without a paper value: kReproduced when stride < bound, kDiffers when not,
/// kNotComputed when stride is empty (e.g. "max |λ| < 1" of a proposition that claims stability).
Claim bound_claim(const std::string& id, const std::string& scenario, const std::string& description,
                  std::optional<double> stride, double bound, const std::string& unit, std::string note);

}  // namespace stride::studies
