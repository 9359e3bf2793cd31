#pragma once
/// @file
/// Mathematical constants shared by the whole stack (header only, no dependencies).

namespace uvms::math {

/// pi to double precision (the nearest double; std::numbers::pi is C++20).
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace uvms::math
