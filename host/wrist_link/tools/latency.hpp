#pragma once
// Setpoint -> JointState latency by tagging: the client puts a sequence tag in each setpoint's grip
// (the simulated wrist does not drive the gripper; its firmware copies the newest accepted
// setpoint's grip into every JointState), and the first JointState carrying a tag closes that
// setpoint's latency: host write (CLOCK_REALTIME just before send) -> JointState receive timestamp.

#include <array>
#include <cstdint>
#include <vector>

namespace laprob::wrist_client {

/// Grip tag k of setpoint number `index`: 0.1 rad + 2 mrad * (index mod kTagCount), exactly on the
/// Grip signals' 2 mrad grid of Setpoint and JointState.
class LatencyTracker {
 public:
  static constexpr int kTagCount = 400;          ///< tags repeat every 400 setpoints (0.4 s)
  static constexpr double kGripStepRad = 0.002;  ///< the Grip signals' resolution
  static constexpr int kTagBaseRaw = 50;         ///< 0.1 rad

  /// Grip value to send with setpoint `index`.
  static double grip_for(std::uint64_t index);
  /// A setpoint carrying grip_for(index) was written at `sent_ns`.
  void on_sent(std::uint64_t index, std::int64_t sent_ns);
  /// A JointState with `grip_rad` arrived at `rx_ns`; records a latency if it closes a setpoint.
  void on_joint_state(double grip_rad, std::int64_t rx_ns);
  /// Stops matching (setpoints sent afterwards without tags are not tracked).
  void clear();

  /// Latencies recorded, ns.
  const std::vector<std::int64_t>& samples() const { return samples_; }
  /// Setpoints sent with a tag / never echoed (superseded before a JointState, or lost).
  std::uint64_t sent() const { return sent_; }

 private:
  struct Slot {
    std::int64_t sent_ns = 0;
    bool open = false;
  };
  std::array<Slot, kTagCount> slots_{};
  std::vector<std::int64_t> samples_;
  std::uint64_t sent_ = 0;
};

/// The q-quantile (0..1) of `v` by nearest rank (v is sorted in place); 0 if empty.
std::int64_t quantile(std::vector<std::int64_t>& v, double q);

}  // namespace laprob::wrist_client
