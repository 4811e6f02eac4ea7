#pragma once
/// \file names.hpp
/// Mode and guard names of the Visser SLIP family (passive SLIP, V-SLIP, V-SLIP with feet and
/// with knees), so that callers refer to them by constant instead of by a string literal.

namespace stride::models::slip {

// Passive SLIP (passive_slip.hpp) and V-SLIP (vslip.hpp) modes.
inline constexpr const char* kSingleSupport = "single";  ///< passive SLIP and V-SLIP single support
inline constexpr const char* kDoubleSupport = "double";  ///< passive SLIP double support
inline constexpr const char* kVslipSingle = "single";    ///< V-SLIP single support (VslipPhase::kSingle)

// Swing-leg models (vslip_feet.hpp, vslip_knees.hpp) modes.
inline constexpr const char* kSwingSingle = "single_support";           ///< swing leg moving
inline constexpr const char* kSwingSingleHold = "single_support_hold";  ///< knees: swing leg held
inline constexpr const char* kSwingDouble = "double_support";           ///< both legs out of the band
inline constexpr const char* kSwingDoubleBand = "double_support_band";  ///< rear leg in the transition band

// Guards.
inline constexpr const char* kTouchdownGuard = "touchdown";    ///< swing foot reaches the ground
inline constexpr const char* kLiftoffGuard = "liftoff";        ///< passive SLIP / V-SLIP rear leg leaves
inline constexpr const char* kSwingLiftOffGuard = "lift_off";  ///< swing-leg models: rear leg leaves
inline constexpr const char* kFallGuard = "fall";
inline constexpr const char* kFlightGuard = "flight";
inline constexpr const char* kBackwardsGuard = "backwards";
inline constexpr const char* kLeadingLiftoffGuard = "leading_liftoff";
inline constexpr const char* kFrontLiftOffGuard = "front_lift_off";

}  // namespace stride::models::slip
