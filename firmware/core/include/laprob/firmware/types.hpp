#pragma once
/// Small fixed-size value types shared by the firmware core.

#include <array>
#include <cstddef>
#include <cstdint>

namespace laprob::firmware {

/// Number of linear motors driving the wrist (legs 1..3 at 90, 210, 330 deg).
inline constexpr std::size_t kMotorCount = 3;

/// One value per motor.
using MotorArray = std::array<float, kMotorCount>;

/// A wrist task-space pose: bend rotation vector (w_x, w_y) with zero torsion, and thrust.
struct TaskPose {
  float w_x_rad = 0.0f;   ///< bend rotation vector, x component
  float w_y_rad = 0.0f;   ///< bend rotation vector, y component
  float thrust_m = 0.0f;  ///< s: base centre to platform centre
};

/// A Cartesian vector (tip force, tip position) in the wrist base frame.
struct Vec3 {
  float x = 0.0f;  ///< x component
  float y = 0.0f;  ///< y component
  float z = 0.0f;  ///< z component (shaft axis)
};

}  // namespace laprob::firmware
