#include "laprob/common/arms/dh_chain.hpp"
#include "laprob/common/detail/fast_math.hpp"

#include <algorithm>
#include <cmath>

namespace laprob::arms {

void forward(const Description& d, const Joints& q, ChainFrames& out) noexcept {
  const int n = d.joint_count;
  out.count = n;
  // The accumulated frame: rotation columns x, y, z and origin p, in the base frame.
  Eigen::Vector3d x = d.T_base_chain.linear().col(0);
  Eigen::Vector3d y = d.T_base_chain.linear().col(1);
  Eigen::Vector3d z = d.T_base_chain.linear().col(2);
  Eigen::Vector3d p = d.T_base_chain.translation();
  out.origin[0] = p;
  for (int i = 0; i < n; ++i) {
    const DhJoint& j = d.joints[static_cast<std::size_t>(i)];
    const bool revolute = j.type == JointType::kRevolute;
    const double theta = revolute ? j.theta_rad + q[i] : j.theta_rad;
    const double dd = revolute ? j.d_m : j.d_m + q[i];
    const double ct = std::cos(theta), st = std::sin(theta);
    const double ca = std::cos(j.alpha_rad), sa = std::sin(j.alpha_rad);
    const std::size_t k = static_cast<std::size_t>(i);
    out.type[k] = j.type;
    if (d.convention == DhConvention::kStandard) {
      // RotZ(theta) TransZ(d) TransX(a) RotX(alpha); the joint moves about the incoming z.
      out.axis[k] = z;
      out.axis_point[k] = p;
      const Eigen::Vector3d xr = ct * x + st * y;
      const Eigen::Vector3d yr = ct * y - st * x;
      p += dd * z + j.a_m * xr;
      x = xr;
      y = ca * yr + sa * z;
      z = ca * z - sa * yr;
    } else {
      // RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i); the joint moves about the new z.
      p += j.a_m * x;
      const Eigen::Vector3d ya = ca * y + sa * z;
      const Eigen::Vector3d za = ca * z - sa * y;
      out.axis[k] = za;
      out.axis_point[k] = p;
      const Eigen::Vector3d xr = ct * x + st * ya;
      y = ct * ya - st * x;
      x = xr;
      z = za;
      p += dd * z;
    }
    out.origin[k + 1] = p;
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = p;
  out.flange = t * d.T_chain_flange;
}

Eigen::Isometry3d flange_pose(const Description& d, const Joints& q) noexcept {
  ChainFrames f;
  forward(d, q, f);
  return f.flange;
}

Jacobian flange_jacobian(const ChainFrames& f) noexcept {
  Jacobian j(6, f.count);
  const Eigen::Vector3d pf = f.flange.translation();
  for (int i = 0; i < f.count; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    if (f.type[k] == JointType::kPrismatic) {
      j.col(i).head<3>() = f.axis[k];
      j.col(i).tail<3>().setZero();
    } else {
      j.col(i).head<3>() = f.axis[k].cross(pf - f.axis_point[k]);
      j.col(i).tail<3>() = f.axis[k];
    }
  }
  return j;
}

Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxJoints> point_jacobian(const ChainFrames& f,
                                                                                      int k) noexcept {
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxJoints> j(3, f.count);
  j.setZero();
  const int last = std::clamp(k, 0, f.count);
  const Eigen::Vector3d pe = f.origin[static_cast<std::size_t>(last)];
  for (int i = 0; i < last; ++i) {
    const std::size_t m = static_cast<std::size_t>(i);
    j.col(i) = f.type[m] == JointType::kPrismatic ? f.axis[m] : f.axis[m].cross(pe - f.axis_point[m]);
  }
  return j;
}

Vector6 pose_error(const Eigen::Isometry3d& target, const Eigen::Isometry3d& current) noexcept {
  Vector6 e;
  e.head<3>() = target.translation() - current.translation();
  const Eigen::Matrix3d m = target.linear() * current.linear().transpose();
  const Eigen::Vector3d v(0.5 * (m(2, 1) - m(1, 2)), 0.5 * (m(0, 2) - m(2, 0)), 0.5 * (m(1, 0) - m(0, 1)));
  const double c = 0.5 * (m.trace() - 1.0);
  const double s = v.norm();
  if (c > -0.9) {
    // v = sin(theta) axis; theta = atan2(s, c) is accurate for every angle away from pi.
    const double theta = ::laprob::detail::fast_atan2(s, c);  // within ~2.5 ulp (detail/fast_math.hpp)
    e.tail<3>() = s > 1e-300 ? (theta / s) * v : v;
  } else {
    // Near pi the antisymmetric part loses the axis: the quaternion route keeps it.
    const Eigen::AngleAxisd aa(m);
    e.tail<3>() = aa.angle() * aa.axis();
  }
  return e;
}

double reach_bound_m(const Description& d) noexcept {
  double r = d.T_chain_flange.translation().norm();
  for (int i = 0; i < d.joint_count; ++i) {
    const DhJoint& j = d.joints[static_cast<std::size_t>(i)];
    double dd = std::abs(j.d_m);
    if (j.type == JointType::kPrismatic) dd = std::max(std::abs(j.d_m + j.min), std::abs(j.d_m + j.max));
    r += std::abs(j.a_m) + dd;
  }
  return r;
}

}  // namespace laprob::arms
