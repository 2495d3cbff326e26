#pragma once
/// @file
/// What the haptic master measures, and a sample of it as the teleop pipeline consumes it.
///
/// Frames: the master's base frame {M} is the device's own (Omega-like: x to the operator's right,
/// y up, z towards the operator); the handle frame {H} is the handle's. The pipeline maps {M} into
/// the trocar frame through a fixed registration (pipeline.hpp).

#include <Eigen/Geometry>
#include <cstdint>

namespace laprob::teleop {

/// The buttons bitmask of a master datagram. Bits not listed here must be zero on the wire.
namespace buttons {
inline constexpr std::uint32_t kClutch = 1u << 0;           ///< held: the tool holds, master motion is not followed
inline constexpr std::uint32_t kOperatorPresent = 1u << 1;  ///< dead-man / head-in sensor: required to follow
inline constexpr std::uint32_t kCoag = 1u << 2;             ///< coagulation pedal (passed through)
inline constexpr std::uint32_t kCut = 1u << 3;              ///< cut pedal (passed through)
inline constexpr std::uint32_t kCamera = 1u << 4;           ///< camera-control pedal (passed through)
inline constexpr std::uint32_t kKnownMask = 0x1Fu;          ///< every defined bit
}  // namespace buttons

/// One reading of the master device.
struct MasterReading {
  Eigen::Vector3d p_master_handle_m = Eigen::Vector3d::Zero();                     ///< handle position in {M}
  Eigen::Quaterniond q_master_handle = Eigen::Quaterniond::Identity();             ///< handle orientation in {M}
  double gripper_rad = 0.0;                                                        ///< gripper opening angle
  std::uint32_t buttons = 0;                                                       ///< `buttons::` bitmask

  /// True when every bit of `mask` is set.
  bool pressed(std::uint32_t mask) const { return (buttons & mask) == mask; }
};

/// A decoded, accepted master reading with its provenance: what the pipeline consumes each cycle.
struct MasterSample {
  MasterReading reading;            ///< pose, gripper, buttons
  std::uint32_t sequence = 0;       ///< the datagram's sequence number
  std::uint64_t sender_time_ns = 0; ///< the sender's monotonic clock at sampling
  double rx_time_s = 0.0;           ///< the receiver's clock when it was accepted (freshness)
};

}  // namespace laprob::teleop
