#include "laprob/common/exact_instrument.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace laprob::exact {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// Coordinate indices in Joints / Vector7.
constexpr int kRho = 2;
constexpr int kThrust = 6;

/// Comparisons of rho and s in the active-set logic (metres).
constexpr double kActiveSetTol = 1e-12;

Eigen::Vector3d to_eigen(const wrist::Vec3<double>& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

Eigen::Matrix3d to_eigen(const wrist::Mat3<double>& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = m.m[i][j];
  }
  return r;
}

Eigen::Matrix3d rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d r;
  r << c, -s, 0.0,  //
      s, c, 0.0,    //
      0.0, 0.0, 1.0;
  return r;
}

/// 0_3R from the sines and cosines of phi and psi (the VLRI's closed form; column 2 is u).
Eigen::Matrix3d rotation_0_3_sc(double sf, double cf, double sp, double cp) {
  Eigen::Matrix3d r;
  r << sf * sp, -cf, sf * cp,  //
      cp, 0.0, -sp,            //
      cf * sp, sf, cf * cp;
  return r;
}

/// Rotation vector of a rotation matrix (angle in [0, pi]), accurate near the identity.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

/// The left Jacobian of SO(3) at w: d/dt exp([w]) = [J_l(w) w'] exp([w]).
/// J_l = I + A [w] + B [w]^2, A = (1 - cos t)/t^2 = sinc(t/2)^2 / 2, B = (t - sin t)/t^3.
Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& w) {
  const double t = w.norm();
  const double h = wrist::sin_over_x(0.5 * t);
  const double a = 0.5 * h * h;
  const double t2 = t * t;
  const double b = t < 0.1 ? (1.0 / 6.0) - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0))
                           : (t - std::sin(t)) / (t2 * t);
  Eigen::Matrix3d k;
  k << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

/// Everything the forward kinematics computes and the Jacobian reuses.
struct Kinematics {
  Eigen::Vector3d tip;        ///< tip position in {0}
  Eigen::Matrix3d R_tool;     ///< tool frame G in {0}
  Eigen::Matrix3d R0b;        ///< wrist base frame in {0}
  Eigen::Vector3d o4;         ///< origin of {4}
  Eigen::Vector3d u;          ///< shaft direction z4
  double sin_phi = 0.0, cos_phi = 0.0;
  wrist::Task<double> x;
};

Kinematics kinematics(const Config& cfg, const Joints& q) {
  Kinematics k;
  const double sf = std::sin(q.phi_rad), cf = std::cos(q.phi_rad);
  const double sp = std::sin(q.psi_rad), cp = std::cos(q.psi_rad);
  k.sin_phi = sf;
  k.cos_phi = cf;
  const Eigen::Matrix3d r03 = rotation_0_3_sc(sf, cf, sp, cp);
  k.u = r03.col(2);
  k.o4 = q.rho_m * k.u;
  // 0_bR = 0_3R RotZ(gamma) RotZ(zeta).
  const double a = q.gamma_rad + cfg.base_rotation_rad;
  const double ca = std::cos(a), sa = std::sin(a);
  k.R0b.col(0) = ca * r03.col(0) + sa * r03.col(1);
  k.R0b.col(1) = ca * r03.col(1) - sa * r03.col(0);
  k.R0b.col(2) = k.u;
  k.x = task(q);
  const wrist::PlatformPose<double> pp = wrist::platform_pose(cfg.wrist, k.x);
  const Eigen::Vector3d base = k.o4 - cfg.base_offset_m * k.u;
  k.tip = base + k.R0b * to_eigen(pp.tip_m);
  k.R_tool = k.R0b * to_eigen(pp.R) * rot_z(-cfg.base_rotation_rad) * tool_rotation_at_home();
  return k;
}

Jacobian jacobian_from(const Config& cfg, const Kinematics& k) {
  Jacobian j;
  // Pivots: rotations about axes through the trocar origin (vlri eq. 18: omega_phi = e_y,
  // omega_psi = (cos phi, 0, -sin phi)); every point of the instrument moves with omega x p.
  const Eigen::Vector3d w_phi = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d w_psi(k.cos_phi, 0.0, -k.sin_phi);
  j.col(0) << w_phi.cross(k.tip), w_phi;
  j.col(1) << w_psi.cross(k.tip), w_psi;
  j.col(2) << k.u, Eigen::Vector3d::Zero();
  j.col(3) << k.u.cross(k.tip - k.o4), k.u;
  const Eigen::Matrix3d jtx = to_eigen(wrist::tip_task_jacobian(cfg.wrist, k.x));
  const Eigen::Matrix3d jl = left_jacobian(Eigen::Vector3d(k.x.wx_rad, k.x.wy_rad, 0.0));
  j.col(4) << k.R0b * jtx.col(0), k.R0b * jl.col(0);
  j.col(5) << k.R0b * jtx.col(1), k.R0b * jl.col(1);
  j.col(6) << k.R0b * jtx.col(2), Eigen::Vector3d::Zero();
  return j;
}

/// Residual (position; rotation vector) of the target relative to the current tip, in {0}.
Vector6 residual(const Eigen::Isometry3d& target, const Kinematics& k) {
  Vector6 e;
  e.head<3>() = target.translation() - k.tip;
  e.tail<3>() = rotation_log(target.linear() * k.R_tool.transpose());
  return e;
}

/// Of gamma + 2 k pi, the one in range nearest `reference` (or gamma itself when none is).
double wrap_roll(double gamma, double reference, double gamma_max) {
  double best = gamma;
  double best_distance = -1.0;
  for (int k = -3; k <= 3; ++k) {
    const double g = gamma + 2.0 * kPi * k;
    const double distance = std::abs(g - reference);
    if (std::abs(g) <= gamma_max && (best_distance < 0.0 || distance < best_distance)) {
      best = g;
      best_distance = distance;
    }
  }
  return best;
}

/// Newton on the six coordinates other than `fixed`, which is set to `value`.
Status newton(const Config& cfg, const Eigen::Isometry3d& target, int fixed, double value,
              const SolveOptions& options, Vector7& x, Result& r) {
  x[fixed] = value;
  for (int k = 0;; ++k) {
    const Kinematics kin = kinematics(cfg, from_vector(x));
    const Vector6 e = residual(target, kin);
    r.position_error_m = e.head<3>().norm();
    r.orientation_error_rad = e.tail<3>().norm();
    if (!std::isfinite(r.position_error_m) || !std::isfinite(r.orientation_error_rad)) {
      return Status::kSingular;
    }
    if (r.position_error_m <= options.tolerance.position_m &&
        r.orientation_error_rad <= options.tolerance.orientation_rad) {
      return Status::kOk;
    }
    if (k >= options.max_iterations) return Status::kNotConverged;
    const Jacobian j = jacobian_from(cfg, kin);
    Matrix6 a;
    for (int c = 0, col = 0; c < 7; ++c) {
      if (c != fixed) a.col(col++) = j.col(c);
    }
    const Vector6 dx = a.partialPivLu().solve(e);
    if (!dx.allFinite()) return Status::kSingular;
    for (int c = 0, col = 0; c < 7; ++c) {
      if (c != fixed) x[c] += dx[col++];
    }
    ++r.iterations;
  }
}

/// One attempt from the start x: the active-set loop over the 7th equation (s = s_fix or
/// rho = rho_comfort). `fix_rho` / `s_fix` give the starting active constraint.
Status attempt(const Config& cfg, const Eigen::Isometry3d& target, double s_cmd, bool fix_rho, double s_fix,
               const SolveOptions& options, Vector7& x, Result& r, bool& adjusted) {
  const Redundancy& red = options.redundancy;
  bool returned_to_command = false;
  for (int phase = 0; phase < 4; ++phase) {
    ++r.phases;
    const Status st = fix_rho ? newton(cfg, target, kRho, red.rho_comfort_m, options, x, r)
                              : newton(cfg, target, kThrust, s_fix, options, x, r);
    if (st != Status::kOk) return st;
    if (!red.enabled) break;
    if (!fix_rho) {
      const bool retract = x[kRho] < red.rho_comfort_m - kActiveSetTol && s_fix > red.min_thrust_m + kActiveSetTol;
      const bool extend = x[kRho] > red.rho_comfort_m + kActiveSetTol && s_fix < s_cmd - kActiveSetTol;
      if ((retract && !returned_to_command) || extend) {
        fix_rho = true;
        continue;
      }
      break;
    }
    if (x[kThrust] > s_cmd) {  // the target no longer needs the retraction
      fix_rho = false;
      s_fix = s_cmd;
      returned_to_command = true;
      continue;
    }
    if (x[kThrust] < red.min_thrust_m) {  // as far as the thrust may go
      fix_rho = false;
      s_fix = red.min_thrust_m;
      continue;
    }
    break;
  }
  adjusted = fix_rho || std::abs(x[kThrust] - s_cmd) > kActiveSetTol;
  return Status::kOk;
}

bool valid_rotation(const Eigen::Matrix3d& r) {
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).isZero(1e-6) && r.determinant() > 0.0;
}

}  // namespace

Vector7 to_vector(const Joints& q) {
  Vector7 v;
  v << q.phi_rad, q.psi_rad, q.rho_m, q.gamma_rad, q.wx_rad, q.wy_rad, q.s_m;
  return v;
}

Joints from_vector(const Vector7& v) { return Joints{v[0], v[1], v[2], v[3], v[4], v[5], v[6]}; }

wrist::Task<double> task(const Joints& q) {
  wrist::Task<double> x;
  x.wx_rad = q.wx_rad;
  x.wy_rad = q.wy_rad;
  x.s_m = q.s_m;
  return x;
}

vlri::Joints shaft(const Joints& q) { return vlri::Joints{q.phi_rad, q.psi_rad, q.rho_m, q.gamma_rad, 0.0, 0.0}; }

Eigen::Matrix3d tool_rotation_at_home() {
  Eigen::Matrix3d c;
  c << 0.0, 0.0, 1.0,  //
      -1.0, 0.0, 0.0,  //
      0.0, -1.0, 0.0;
  return c;
}

Eigen::Isometry3d base_in_frame4(const Config& cfg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rot_z(cfg.base_rotation_rad);
  t.translation() = Eigen::Vector3d(0.0, 0.0, -cfg.base_offset_m);
  return t;
}

Eigen::Isometry3d base_pose(const Config& cfg, const Joints& q) {
  return vlri::frame_pose(shaft(q), 4) * base_in_frame4(cfg);
}

Eigen::Isometry3d tip_in_base(const Config& cfg, const wrist::Task<double>& x) {
  const wrist::PlatformPose<double> pp = wrist::platform_pose(cfg.wrist, x);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = to_eigen(pp.R) * rot_z(-cfg.base_rotation_rad) * tool_rotation_at_home();
  t.translation() = to_eigen(pp.tip_m);
  return t;
}

Eigen::Isometry3d forward_kinematics(const Config& cfg, const Joints& q) {
  const Kinematics k = kinematics(cfg, q);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = k.R_tool;
  t.translation() = k.tip;
  return t;
}

Eigen::Isometry3d end_effector_pose(const Config& cfg, const Joints& q) {
  vlri::Config vc;
  vc.shaft_length_m = cfg.shaft_length_m;
  return vlri::end_effector_pose(vc, shaft(q));
}

Jacobian jacobian(const Config& cfg, const Joints& q) { return jacobian_from(cfg, kinematics(cfg, q)); }

wrist::Task<double> task_from_vlri(const Config& cfg, double alpha_rad, double beta_rad, double s_m) {
  const double ca = std::cos(alpha_rad), sa = std::sin(alpha_rad);
  const double cb = std::cos(beta_rad), sb = std::sin(beta_rad);
  const Eigen::Vector3d t = rot_z(-cfg.base_rotation_rad) * Eigen::Vector3d(-sa * cb, -sb, ca * cb);
  const double theta = std::atan2(std::hypot(t.x(), t.y()), t.z());
  const double f = 1.0 / wrist::sin_over_x(theta);
  wrist::Task<double> x;
  x.wx_rad = -f * t.y();
  x.wy_rad = f * t.x();
  x.s_m = s_m;
  return x;
}

bool vlri_from_task(const Config& cfg, const wrist::Task<double>& x, double& alpha_rad, double& beta_rad) {
  if (!wrist::is_finite(x)) return false;
  const Eigen::Vector3d t =
      rot_z(cfg.base_rotation_rad) * to_eigen(wrist::tool_axis(wrist::mid_plane_normal(x)));
  if (!(t.z() > 0.0)) return false;
  beta_rad = std::asin(std::clamp(-t.y(), -1.0, 1.0));
  alpha_rad = std::atan2(-t.x(), t.z());
  return true;
}

double pivot_offset_m(const Config& cfg, double s_m) { return 0.5 * s_m - cfg.base_offset_m; }

vlri::Config vlri_config(const Config& cfg, double s_m) {
  vlri::Config vc;
  vc.tool_length_m = 0.5 * s_m + cfg.wrist.tool_length_m;
  vc.shaft_length_m = cfg.shaft_length_m + pivot_offset_m(cfg, s_m);
  vc.limits = cfg.shaft_limits;
  vc.singularity = cfg.singularity;
  return vc;
}

const char* to_string(Seed s) {
  switch (s) {
    case Seed::kVlri: return "vlri";
    case Seed::kZeroTorsion: return "zero-torsion";
  }
  return "unknown";
}

const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidTarget: return "invalid target";
    case Status::kSeedRefused: return "closed-form seed refused the target";
    case Status::kSingular: return "Newton system singular";
    case Status::kNotConverged: return "not converged";
    case Status::kShaftRefused: return "shaft range or guard violated";
    case Status::kWristRefused: return "wrist out of range or monitor tripped";
  }
  return "unknown";
}

vlri::Status closed_form(const Config& cfg, const Eigen::Isometry3d& T_trocar_tip, double thrust_m, Seed seed,
                         const std::optional<Joints>& previous, Joints& out) {
  if (!T_trocar_tip.matrix().allFinite() || !std::isfinite(thrust_m)) return vlri::Status::kNonFinite;
  const Eigen::Matrix3d R_G = T_trocar_tip.linear();
  if (!valid_rotation(R_G)) return vlri::Status::kNotARotation;
  const double offset = pivot_offset_m(cfg, thrust_m);
  Joints q;
  q.s_m = thrust_m;
  if (seed == Seed::kVlri) {
    const vlri::Config vc = vlri_config(cfg, thrust_m);
    std::optional<vlri::Joints> prev;
    if (previous) prev = vlri::Joints{previous->phi_rad, previous->psi_rad, previous->rho_m + offset,
                                      previous->gamma_rad, 0.0, 0.0};
    vlri::Joints qv;
    const vlri::Status st = vlri::inverse_kinematics(vc, T_trocar_tip, prev, qv);
    if (st != vlri::Status::kOk) return st;
    const wrist::Task<double> x = task_from_vlri(cfg, qv.alpha_rad, qv.beta_rad, thrust_m);
    q.phi_rad = qv.phi_rad;
    q.psi_rad = qv.psi_rad;
    q.rho_m = qv.rho_m - offset;
    q.gamma_rad = qv.gamma_rad;
    q.wx_rad = x.wx_rad;
    q.wy_rad = x.wy_rad;
    out = q;
    return vlri::Status::kOk;
  }
  // Zero torsion. Eqs. (3)-(8) on the fixed-centre model: the mid-plane centre o4' lies d' before
  // the tip along the tool axis a = -Y_G.
  const Eigen::Vector3d a = -R_G.col(1);
  const Eigen::Vector3d o = T_trocar_tip.translation() - (0.5 * thrust_m + cfg.wrist.tool_length_m) * a;
  const double rho = o.norm();
  if (rho < cfg.singularity.rho_min_m) return vlri::Status::kRhoNearZero;
  const double h = std::hypot(o.x(), o.z());
  q.phi_rad = std::atan2(o.x(), o.z());
  q.psi_rad = std::atan2(-o.y(), h);
  if (std::abs(q.psi_rad) > 0.5 * kPi - cfg.singularity.psi_margin_rad) return vlri::Status::kPsiNearSingular;
  q.rho_m = rho - offset;
  // 0_GR = 0_3R RotZ(gamma) S(w4) C with S zero-torsion: M = 3_GR C^T = RotZ(gamma) S(w4)
  // = S(w') RotZ(gamma), w' = RotZ(gamma) w4 the swing carrying e_z to m = M e_z.
  const Eigen::Matrix3d r03 = rotation_0_3_sc(o.x() / h, o.z() / h, -o.y() / rho, h / rho);
  const Eigen::Matrix3d m = r03.transpose() * R_G * tool_rotation_at_home().transpose();
  const Eigen::Vector3d mz = m.col(2);
  const double sin_theta = std::hypot(mz.x(), mz.y());
  const double theta = std::atan2(sin_theta, mz.z());
  const double f = 1.0 / wrist::sin_over_x(theta);
  const Eigen::Vector3d w_swing(-f * mz.y(), f * mz.x(), 0.0);
  Eigen::Vector3d x_twist = m.col(0);
  if (theta > 0.0) x_twist = Eigen::AngleAxisd(-theta, w_swing / theta) * x_twist;
  double gamma = std::atan2(x_twist.y(), x_twist.x());
  const Eigen::Vector3d w4 = rot_z(-gamma) * w_swing;
  const Eigen::Vector3d w = rot_z(-cfg.base_rotation_rad) * w4;
  if (previous) {
    gamma = wrap_roll(gamma, previous->gamma_rad, cfg.shaft_limits.gamma_max_rad);
  } else if (std::abs(gamma) > cfg.shaft_limits.gamma_max_rad) {
    gamma = wrap_roll(gamma, 0.0, cfg.shaft_limits.gamma_max_rad);
  }
  q.gamma_rad = gamma;
  q.wx_rad = w.x();
  q.wy_rad = w.y();
  out = q;
  return vlri::Status::kOk;
}

Result solve(const Config& cfg, const Eigen::Isometry3d& T_trocar_tip, double thrust_m,
             const std::optional<Solution>& previous, const SolveOptions& options, Solution& out) {
  Result r;
  if (!T_trocar_tip.matrix().allFinite() || !std::isfinite(thrust_m) || !valid_rotation(T_trocar_tip.linear())) {
    r.status = Status::kInvalidTarget;
    return r;
  }
  {
    wrist::Task<double> x;
    x.s_m = thrust_m;
    if (wrist::check_task_range(cfg.wrist_limits, x) != wrist::Status::kOk) {
      r.status = Status::kWristRefused;
      r.wrist = wrist::Status::kOutOfRange;
      return r;
    }
  }
  const Redundancy& red = options.redundancy;
  Vector7 x;
  bool adjusted = false;
  Status st = Status::kNotConverged;
  if (previous && options.warm_start) {
    // Start from the previous cycle's joints and its active constraint.
    x = to_vector(previous->q);
    bool fix_rho = false;
    double s_fix = thrust_m;
    if (red.enabled && previous->thrust_adjusted) {
      if (std::abs(previous->q.s_m - red.min_thrust_m) <= kActiveSetTol) {
        s_fix = red.min_thrust_m;
      } else {
        fix_rho = true;
      }
    }
    st = attempt(cfg, T_trocar_tip, thrust_m, fix_rho, s_fix, options, x, r, adjusted);
    r.warm_started = st == Status::kOk;
  }
  if (st != Status::kOk && (!previous || !options.warm_start || options.fall_back_to_seed)) {
    r.fell_back = previous && options.warm_start;
    Joints seed;
    const std::optional<Joints> prev = previous ? std::optional<Joints>(previous->q) : std::nullopt;
    const vlri::Status vs = closed_form(cfg, T_trocar_tip, thrust_m, options.seed, prev, seed);
    if (vs != vlri::Status::kOk) {
      r.status = Status::kSeedRefused;
      r.shaft = vs;
      return r;
    }
    x = to_vector(seed);
    st = attempt(cfg, T_trocar_tip, thrust_m, false, thrust_m, options, x, r, adjusted);
  }
  if (st != Status::kOk) {
    r.status = st;
    return r;
  }

  Solution s;
  s.q = from_vector(x);
  s.thrust_adjusted = adjusted;
  s.q.gamma_rad =
      wrap_roll(s.q.gamma_rad, previous ? previous->q.gamma_rad : 0.0, cfg.shaft_limits.gamma_max_rad);
  vlri::Config vc;
  vc.limits = cfg.shaft_limits;
  vc.singularity = cfg.singularity;
  const vlri::Joints qs = shaft(s.q);
  r.shaft = vlri::check_singularity(vc, qs);
  if (r.shaft == vlri::Status::kOk) r.shaft = vlri::check_limits(vc, qs);
  if (r.shaft != vlri::Status::kOk) {
    r.status = Status::kShaftRefused;
    return r;
  }
  if (options.check_wrist) {
    r.wrist = wrist::inverse_kinematics_checked(cfg.wrist, cfg.wrist_limits, task(s.q), s.wrist_ik, &s.monitors);
  } else {
    r.wrist = wrist::check_task_range(cfg.wrist_limits, task(s.q));
  }
  if (r.wrist != wrist::Status::kOk) {
    r.status = Status::kWristRefused;
    return r;
  }
  out = s;
  return r;
}

TipError tip_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  TipError e;
  e.position_m = (a.translation() - b.translation()).norm();
  e.orientation_rad = Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle();
  return e;
}

void ErrorStats::add(const TipError& e) {
  ++count;
  const double n = static_cast<double>(count);
  mean_position_m += (e.position_m - mean_position_m) / n;
  mean_orientation_rad += (e.orientation_rad - mean_orientation_rad) / n;
  max_position_m = std::max(max_position_m, e.position_m);
  max_orientation_rad = std::max(max_orientation_rad, e.orientation_rad);
}

CorrectionReport compare_correction(const Config& cfg, const std::vector<Eigen::Isometry3d>& targets,
                                    double thrust_m, const SolveOptions& options) {
  CorrectionReport rep;
  double iterations = 0.0;
  std::size_t solved = 0;
  for (const Eigen::Isometry3d& t : targets) {
    for (const Seed seed : {Seed::kVlri, Seed::kZeroTorsion}) {
      Joints q;
      if (closed_form(cfg, t, thrust_m, seed, std::nullopt, q) != vlri::Status::kOk) {
        ++(seed == Seed::kVlri ? rep.vlri_seed_refused : rep.zero_torsion_seed_refused);
        continue;
      }
      const TipError e = tip_error(forward_kinematics(cfg, q), t);
      (seed == Seed::kVlri ? rep.vlri_seed : rep.zero_torsion_seed).add(e);
    }
    Solution s;
    const Result r = solve(cfg, t, thrust_m, std::nullopt, options, s);
    if (!r.ok()) {
      ++rep.solve_failed;
      continue;
    }
    rep.corrected.add(tip_error(forward_kinematics(cfg, s.q), t));
    rep.max_iterations = std::max(rep.max_iterations, r.iterations);
    iterations += r.iterations;
    ++solved;
  }
  rep.mean_iterations = solved > 0 ? iterations / static_cast<double>(solved) : 0.0;
  return rep;
}

}  // namespace laprob::exact
