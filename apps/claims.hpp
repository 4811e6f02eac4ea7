#pragma once
/// \file claims.hpp
/// Claims checked by `stride report`: a registry of functions, keyed by id, that compare a
/// quantity computed from a full simulation ("stride") with a reference value ("paper":
/// an analytic result or a published number) under a tolerance fixed in code beforehand.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "run.hpp"

namespace stride::cli {

/// Outcome of one claim.
enum class Verdict {
  kReproduced,   ///< within tolerance (or the one-sided condition holds)
  kDiffers,      ///< computed, outside tolerance
  kNotComputed,  ///< the run failed or produced too little to compute the quantity
};

/// "reproduced", "differs", "not-computed".
std::string_view to_string(Verdict verdict);

/// A checked claim, as written to claims.json.
struct ClaimResult {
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

/// A claim computed outside the registry (a study): fills the fields and decides the verdict by
/// the relative tolerance — kReproduced when |(stride − paper)/paper| ≤ tolerance, kDiffers
/// otherwise, kNotComputed when either value is missing.
ClaimResult make_claim(const std::string& id, const std::string& scenario, const std::string& description,
                       std::optional<double> paper, std::optional<double> stride, const std::string& unit,
                       double tolerance, std::string note);

/// A claim of the registry.
struct ClaimDefinition {
  std::string id;           ///< e.g. "classic.bouncing_ball.impact_time_1"
  std::string model;        ///< the registry model whose runs it needs
  std::string description;  ///< the quantity
  std::string unit;
  double tolerance = 0.0;  ///< relative, fixed before any comparison
  /// When set, the relative tolerance follows from the scenario alone (e.g. one grid step of
  /// [basin] relative to the reference), by a rule fixed here, before any comparison; it then
  /// replaces `tolerance`.
  std::function<double(const Scenario& scenario)> tolerance_rule;
  /// The reference value from the scenario alone (parameters, initial state), when it does not
  /// need the run; lets claims.json show the reference even when the run failed. May be empty.
  std::function<double(const Scenario& scenario)> reference;
  /// Computes the claim from a completed, non-failed run; fills paper, stride, verdict, note.
  std::function<void(const RunRecord& run, ClaimResult& result)> evaluate;
};

/// All claims, sorted by id.
const std::vector<ClaimDefinition>& claim_registry();

/// The claim called `id`, or nullptr.
const ClaimDefinition* find_claim(std::string_view id);

/// The known ids, comma separated (for diagnostics).
std::string known_claim_ids();

/// Checks `claim` on `run`. A run that did not complete, or stopped with solver_failure or
/// non_finite, gives kNotComputed with stride = null and a note saying why; so does an
/// exception of the claim function.
ClaimResult evaluate_claim(const ClaimDefinition& claim, const RunRecord& run);

/// Writes `results` as a JSON list of {id, scenario, description, paper, stride, unit,
/// tolerance, relative_difference, verdict, note}. \throws RuntimeFailure on I/O errors.
void write_claims_json(const std::vector<ClaimResult>& results, const std::filesystem::path& path);

}  // namespace stride::cli
