#pragma once
// Pieces shared by the sections of the Visser study (not installed).
#include <array>
#include <optional>
#include <string>

#include "stride/studies/claim.hpp"

namespace stride::studies {

// Speeds: 2 % relative. The paper gives two decimals (rounding alone is up to 0.8 % at 0.64 m/s)
// and leaves open how its reference was fitted (footnote 1) and, for the swing-leg models, the
// swing timing; 2 % is what we accept from those unstated choices. Fixed before comparing.
inline constexpr double kSpeedTolerance = 0.02;
// Cost of transport: 50 % relative. The paper's value (one significant digit) comes from the
// mismatch between the fitted reference and the passive orbit alone (Sec. VI-C: C ≡ 0 for an
// exact reference), so it depends on the fit, which the paper does not give; a factor within
// ±50 % is what we would call the same order. Fixed before comparing.
inline constexpr double kCotTolerance = 0.5;
// The single steps in the ground of the rough-terrain tests [m].
inline constexpr std::array<double, 6> kTerrainSteps{0.01, -0.01, 0.02, -0.02, 0.05, -0.05};

// A claim without a paper value whose verdict is the propositions' claim max |λ| < 1.
inline Claim multiplier_claim(const std::string& id, const std::string& scenario, const std::string& model,
                              std::optional<double> radius, const std::string& note) {
  return bound_claim(
      id, scenario,
      "max |λ| of the closed-loop periodic orbit of the " + model +
          " (Floquet multipliers, variational monodromy with saltation)",
      radius, 1.0, "1",
      "paper value null: Visser et al. give no multipliers; the verdict is the proposition's claim of "
      "asymptotic convergence, max |λ| < 1 (one-sided). " +
          note);
}

}  // namespace stride::studies
