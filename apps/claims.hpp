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
#include "stride/studies/claim.hpp"

namespace stride::cli {

using studies::Claim;
using studies::make_claim;
using studies::to_string;
using studies::Verdict;
/// A checked claim, as written to claims.json (studies/claim.hpp).
using ClaimResult = studies::Claim;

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
