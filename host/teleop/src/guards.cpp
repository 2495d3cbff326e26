#include "laprob/teleop/guards.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace laprob::teleop {

Eigen::Isometry3d apply_workspace(const Workspace& ws, double tool_length_m, const Eigen::Isometry3d& last,
                                  const Eigen::Isometry3d& candidate, ReasonSet& reasons) {
  // Shaft walls act on the wrist centre w = tip + d Y_G (vlri eqs. 3-5); the tip follows rigidly.
  const Eigen::Vector3d offset_m = tool_length_m * candidate.linear().col(1);
  const Eigen::Vector3d w_last = last.translation() + tool_length_m * last.linear().col(1);
  Eigen::Vector3d w = candidate.translation() + offset_m;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();

  const double r_last = w_last.norm();
  const Eigen::Vector3d u_last = r_last > 1e-12 ? Eigen::Vector3d(w_last / r_last) : z;
  const double angle_last = std::acos(std::clamp(u_last.z(), -1.0, 1.0));

  // Cone (apex at the trocar, axis +z): the Euclidean projection, so the shaft slides along the
  // wall; a wrist centre behind the apex (withdrawn through the trocar) projects onto the apex.
  const double cone = std::max(ws.cone_half_angle_rad, angle_last);
  const double r_candidate = w.norm();
  const double angle = r_candidate > 1e-12 ? std::acos(std::clamp(w.z() / r_candidate, -1.0, 1.0)) : 0.0;
  if (angle > cone) {
    reasons.set(Reason::kWorkspaceCone);
    const double along = r_candidate * std::cos(angle - cone);
    if (angle - cone >= 1.5707963267948966 || along <= 0.0) {
      w.setZero();
    } else {
      Eigen::Vector3d lateral(w.x(), w.y(), 0.0);
      lateral = lateral.norm() > 1e-12 ? Eigen::Vector3d(lateral.normalized()) : Eigen::Vector3d::UnitX();
      w = along * (std::cos(cone) * z + std::sin(cone) * lateral);
    }
  }
  // Insertion depth, radially; a wrist centre at the trocar keeps the last target's direction.
  double r = w.norm();
  const Eigen::Vector3d u = r > 1e-9 ? Eigen::Vector3d(w / r) : u_last;
  const double r_min = std::min(ws.insertion_min_m, r_last);
  const double r_max = std::max(ws.insertion_max_m, r_last);
  if (r < r_min) {
    r = r_min;
    reasons.set(Reason::kInsertionMin);
  } else if (r > r_max) {
    r = r_max;
    reasons.set(Reason::kInsertionMax);
  }
  w = r * u;

  Eigen::Vector3d p = w - offset_m;
  bool boxed = false;
  for (int i = 0; i < 3; ++i) {
    const double lo = std::min(ws.box_min_m[i], last.translation()[i]);
    const double hi = std::max(ws.box_max_m[i], last.translation()[i]);
    if (p[i] < lo || p[i] > hi) {
      p[i] = std::clamp(p[i], lo, hi);
      boxed = true;
    }
  }
  if (boxed) reasons.set(Reason::kWorkspaceBox);

  Eigen::Isometry3d out = candidate;
  out.translation() = p;
  return out;
}

Eigen::Isometry3d rate_limit(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to, double max_step_m,
                             double max_step_rad, ReasonSet& reasons) {
  Eigen::Isometry3d out = to;
  const Eigen::Vector3d dp = to.translation() - from.translation();
  const double step_m = dp.norm();
  if (step_m > max_step_m) {
    out.translation() = from.translation() + dp * (max_step_m / step_m);
    reasons.set(Reason::kRateLimitPosition);
  }
  const Eigen::Quaterniond q_from(from.linear());
  const Eigen::Quaterniond q_to(to.linear());
  const double step_rad = q_from.angularDistance(q_to);
  if (step_rad > max_step_rad) {
    out.linear() = q_from.slerp(max_step_rad / step_rad, q_to).normalized().toRotationMatrix();
    reasons.set(Reason::kRateLimitOrientation);
  }
  return out;
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = a.translation() + t * (b.translation() - a.translation());
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  out.linear() = qa.slerp(t, qb).normalized().toRotationMatrix();
  return out;
}

Reason reason_for(vlri::Status s) {
  switch (s) {
    case vlri::Status::kOk:
    case vlri::Status::kNonFinite:
    case vlri::Status::kNotARotation: return Reason::kTargetInvalid;
    case vlri::Status::kRhoNearZero: return Reason::kSingularRho;
    case vlri::Status::kPsiNearSingular: return Reason::kSingularPsi;
    case vlri::Status::kAlphaNearSingular: return Reason::kSingularAlpha;
    case vlri::Status::kPhiOutOfRange:
    case vlri::Status::kPsiOutOfRange:
    case vlri::Status::kRhoOutOfRange:
    case vlri::Status::kGammaOutOfRange:
    case vlri::Status::kAlphaOutOfRange:
    case vlri::Status::kBetaOutOfRange: return Reason::kJointLimit;
  }
  return Reason::kTargetInvalid;
}

double bend_rad(const vlri::Joints& q) {
  return std::acos(std::clamp(std::cos(q.alpha_rad) * std::cos(q.beta_rad), -1.0, 1.0));
}

InstrumentGuardResult apply_instrument_guard(const vlri::Config& instrument, int bisection_steps,
                                             const Eigen::Isometry3d& last,
                                             const std::optional<vlri::Joints>& last_joints,
                                             const Eigen::Isometry3d& candidate, ReasonSet& reasons) {
  return apply_instrument_guard(instrument, std::numeric_limits<double>::infinity(), bisection_steps, last,
                                last_joints, candidate, reasons);
}

InstrumentGuardResult apply_instrument_guard(const vlri::Config& instrument, double max_bend_rad,
                                             int bisection_steps, const Eigen::Isometry3d& last,
                                             const std::optional<vlri::Joints>& last_joints,
                                             const Eigen::Isometry3d& candidate, ReasonSet& reasons) {
  InstrumentGuardResult result;
  vlri::Joints q;
  const vlri::Status s = vlri::inverse_kinematics(instrument, candidate, last_joints, q);
  // The last target's joints: the caller's (the pipeline keeps them with the target), else solved.
  vlri::Joints q_last;
  bool last_ok = true;
  if (last_joints) {
    q_last = *last_joints;
  } else {
    last_ok = vlri::inverse_kinematics(instrument, last, std::nullopt, q_last) == vlri::Status::kOk;
  }
  // The bend limit, widened to the last target's (never bend further out, may bend back in).
  const double bend_limit = last_ok ? std::max(max_bend_rad, bend_rad(q_last)) : max_bend_rad;
  if (s == vlri::Status::kOk && bend_rad(q) <= bend_limit) {
    result.target = candidate;
    result.joints = q;
    result.joints_valid = true;
    return result;
  }
  if (s != vlri::Status::kOk) {
    result.refused = s;
    reasons.set(reason_for(s));
  } else {
    result.bend_refused = true;
    reasons.set(Reason::kBendLimit);
  }

  // Stop at the guard: the largest t in [0, 1) along last -> candidate that is still reachable.
  if (!last_ok) {
    result.target = last;  // the last target is itself refused (never after an accepted cycle): hold
    return result;
  }
  double t_ok = 0.0, t_bad = 1.0;
  vlri::Joints q_ok = q_last;
  for (int i = 0; i < bisection_steps; ++i) {
    const double t = 0.5 * (t_ok + t_bad);
    vlri::Joints q_t;
    if (vlri::inverse_kinematics(instrument, interpolate(last, candidate, t), last_joints, q_t) ==
            vlri::Status::kOk &&
        bend_rad(q_t) <= bend_limit) {
      t_ok = t;
      q_ok = q_t;
    } else {
      t_bad = t;
    }
  }
  result.target = t_ok > 0.0 ? interpolate(last, candidate, t_ok) : last;
  result.joints = q_ok;
  result.joints_valid = true;
  return result;
}

}  // namespace laprob::teleop
