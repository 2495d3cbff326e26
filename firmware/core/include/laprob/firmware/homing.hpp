#pragma once
/// Homing: each motor creeps towards its lower hard stop until its current rises above a
/// threshold; the position reference is set there; then the wrist moves to the home pose.

#include <array>
#include <cstdint>

#include "laprob/firmware/types.hpp"

namespace laprob::firmware {

/// Homing settings.
struct HomingConfig {
  float speed_mps = 2.0e-3f;             ///< creep speed of the motor targets towards the stops
  float return_speed_mps = 10.0e-3f;     ///< speed of the motor targets from the stops to home
  float current_threshold_A = 0.30f;     ///< |current command| that means "at the stop"
  float threshold_time_s = 0.005f;       ///< the threshold must hold this long
  float max_current_A = 0.60f;           ///< current limit while homing (protects the stops)
  float max_travel_m = 9.0e-3f;          ///< no stop within this creep travel -> kHomingFailed
  float timeout_s = 10.0f;               ///< homing taking longer -> kHomingTimeout
  float home_tolerance_m = 20.0e-6f;     ///< |position - home| that ends the move to home
  float settle_time_s = 0.020f;          ///< time within tolerance before homing completes
  MotorArray stop_position_m{};          ///< motor coordinate of each lower stop (the reference)
  TaskPose home_pose{};                  ///< pose the wrist moves to after finding the stops
};

/// Homing phase.
enum class HomingPhase : uint8_t {
  kIdle = 0,      ///< not homing
  kSeek = 1,      ///< creeping towards the stops
  kMoveHome = 2,  ///< all stops found, moving to the home pose
  kDone = 3,      ///< at home; the controller switches to kEnabled
};

/// Homing state (telemetry).
struct HomingState {
  HomingPhase phase = HomingPhase::kIdle;               ///< current phase
  std::array<bool, kMotorCount> found{};                ///< stop found per motor
  std::array<uint32_t, kMotorCount> above_ticks{};      ///< ticks the current stayed above threshold
  MotorArray seek_start_m{};                            ///< position where the seek started
  MotorArray found_at_raw_m{};                          ///< raw position where the stop was found
  uint32_t elapsed_ticks = 0;                           ///< ticks since homing started
  uint32_t settled_ticks = 0;                           ///< ticks within tolerance of home
};

}  // namespace laprob::firmware
