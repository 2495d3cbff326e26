#pragma once
/// @file
/// The KUKA LBR iiwa 7 R800 behind the driving-mechanism interface: iiwa7::solve (closed form
/// with the arm angle, continuity from the previous joints, elbow preference) on the flange pose
/// that the mount implies.

#include <optional>

#include "laprob/common/arms/description.hpp"
#include "laprob/common/arms/mechanism.hpp"
#include "laprob/common/iiwa7.hpp"

namespace laprob::arms {

/// The closed form as a Mechanism.
class Iiwa7ClosedForm final : public Mechanism {
 public:
  /// Builds from a description of kind kIiwa7ClosedForm (validate() must accept it: the iiwa's
  /// S-R-S DH structure); empty otherwise, with the reason in `check`.
  static std::optional<Iiwa7ClosedForm> create(const Description& d, const Mount& mount,
                                               DescriptionCheck& check) noexcept;
  /// Builds directly from the closed form's own configuration.
  Iiwa7ClosedForm(const iiwa7::Config& config, const Mount& mount);

  Kind kind() const noexcept override { return Kind::kIiwa7ClosedForm; }
  int joint_count() const noexcept override { return iiwa7::kNumJoints; }
  const JointLimits& limits() const noexcept override { return limits_; }
  const Mount& mount() const noexcept override { return mount_; }
  Result solve(const Request& request, Solution& out) const noexcept override;
  Eigen::Isometry3d flange_pose(const Joints& q) const noexcept override;
  Jacobian flange_jacobian(const Joints& q) const noexcept override;

  /// The closed form's configuration (geometry, limits, margin).
  const iiwa7::Config& config() const noexcept { return config_; }

 private:
  iiwa7::Config config_;
  Mount mount_;
  JointLimits limits_;
  Description chain_;  // the same arm as a DH table, for the Jacobian
  // The inverses solve applies each cycle, formed once (cache_inverses, after chain_ and mount_).
  Eigen::Isometry3d T_chain_base_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_flange_chain_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_ee_flange_ = Eigen::Isometry3d::Identity();
  bool chain_is_base_ = true;  // the DH chain's frames are the base and the flange (exactly)
  void cache_inverses() noexcept;
};

}  // namespace laprob::arms
