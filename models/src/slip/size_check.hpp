#pragma once
// Size checks shared by the swing-leg model sources (not installed).
#include <Eigen/Core>
#include <sstream>
#include <stdexcept>

namespace stride::models::slip::detail {

/// \throws std::invalid_argument "<what>: expected a or b entries, got n" unless got is a or b.
inline void check_size(const char* what, Eigen::Index got, Eigen::Index a, Eigen::Index b) {
  if (got != a && got != b) {
    std::ostringstream msg;
    msg << what << ": expected " << a << " or " << b << " entries, got " << got;
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace stride::models::slip::detail
