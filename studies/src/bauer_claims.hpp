#pragma once
// Internal: the claims of the Bauer2016 study (bauer_study.hpp).

#include "stride/studies/bauer_study.hpp"

namespace stride::studies {

/// Appends the bauer.<config>.* claims of Bauer2016 Secs. 4.1 and 4.4 to r.claims.
void add_bauer_claims(const BauerStudyOptions& options, BauerStudyResult& r);

}  // namespace stride::studies
