// Gravity torques over the URDF chain of the iiwa 7 R800.

#include "laprob/iiwa_sim/gravity.hpp"

#include <cmath>

namespace laprob::iiwa_sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Joint origins of iiwa7.xacro: translation and roll-pitch-yaw of joint i in link i-1's frame.
struct JointOrigin {
  Eigen::Vector3d xyz;
  Eigen::Vector3d rpy;
};

const std::array<JointOrigin, 7>& joint_origins() {
  static const std::array<JointOrigin, 7> kOrigins = {{
      {{0.0, 0.0, 0.15}, {0.0, 0.0, 0.0}},
      {{0.0, 0.0, 0.19}, {kPi / 2, 0.0, kPi}},
      {{0.0, 0.21, 0.0}, {kPi / 2, 0.0, kPi}},
      {{0.0, 0.0, 0.19}, {kPi / 2, 0.0, 0.0}},
      {{0.0, 0.21, 0.0}, {-kPi / 2, kPi, 0.0}},
      {{0.0, 0.0607, 0.19}, {kPi / 2, 0.0, 0.0}},
      {{0.0, 0.081, 0.0607}, {-kPi / 2, kPi, 0.0}},
  }};
  return kOrigins;
}

// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy_matrix(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

constexpr double kFlangeOffsetM = 0.045;

}  // namespace

LinkFrames link_frames(const iiwa7::Joints& q_rad) noexcept {
  LinkFrames frames;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    const JointOrigin& o = joint_origins()[static_cast<std::size_t>(i)];
    Eigen::Isometry3d joint = Eigen::Isometry3d::Identity();
    joint.translation() = o.xyz;
    joint.linear() = rpy_matrix(o.rpy) * Eigen::AngleAxisd(q_rad[i], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t = t * joint;
    frames.link[static_cast<std::size_t>(i)] = t;
  }
  frames.flange = t * Eigen::Translation3d(0.0, 0.0, kFlangeOffsetM);
  return frames;
}

double potential_energy_J(const GravityConfig& config, const iiwa7::Joints& q_rad) noexcept {
  const LinkFrames f = link_frames(q_rad);
  double v = 0.0;
  for (std::size_t j = 0; j < 7; ++j) {
    v += config.links[j].mass_kg * config.gravity_m_s2 * (f.link[j] * config.links[j].com_m).z();
  }
  v += config.payload.mass_kg * config.gravity_m_s2 * (f.flange * config.payload.com_flange_m).z();
  return v;
}

iiwa7::Joints gravity_torque_Nm(const GravityConfig& config, const iiwa7::Joints& q_rad) noexcept {
  const LinkFrames f = link_frames(q_rad);
  // Centres of mass and weights (base frame) of links 1..7 and the payload.
  std::array<Eigen::Vector3d, 8> com;
  std::array<double, 8> mass{};
  for (std::size_t j = 0; j < 7; ++j) {
    com[j] = f.link[j] * config.links[j].com_m;
    mass[j] = config.links[j].mass_kg;
  }
  com[7] = f.flange * config.payload.com_flange_m;
  mass[7] = config.payload.mass_kg;
  const Eigen::Vector3d g(0.0, 0.0, -config.gravity_m_s2);

  iiwa7::Joints tau = iiwa7::Joints::Zero();
  for (std::size_t i = 0; i < 7; ++i) {
    const Eigen::Vector3d axis = f.link[i].linear().col(2);
    const Eigen::Vector3d p = f.link[i].translation();
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (std::size_t j = i; j < 8; ++j) {
      moment += (com[j] - p).cross(mass[j] * g);
    }
    // The drive holds against gravity's moment about its axis.
    tau[static_cast<Eigen::Index>(i)] = -axis.dot(moment);
  }
  return tau;
}

}  // namespace laprob::iiwa_sim
