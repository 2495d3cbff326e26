#include "laprob/common/iiwa7.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace laprob::iiwa7 {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

// The arm angle is undefined when the wrist centre is this close to the base z axis.
constexpr double kAxisTolerance_m = 1e-10;
// The shoulder-wrist direction is undefined below this distance.
constexpr double kShoulderWristMin_m = 1e-9;
// Rounding slack on the reach (|x_sw| up to d_se + d_ew + this is clamped to stretched).
constexpr double kReachSlack_m = 1e-12;
// Joints this close outside a limit (rounding at an interval boundary) are clamped onto it.
constexpr double kLimitRoundingSlack_rad = 1e-12;

// sin(alpha_i), cos(alpha_i) of the DH table, exact.
constexpr std::array<double, 7> kSinAlpha = {-1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 0.0};
constexpr std::array<double, 7> kCosAlpha = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0};

inline double lin(const Eigen::Vector3d& k, double s, double c) { return k[0] * s + k[1] * c + k[2]; }

inline bool finite(double x) { return std::isfinite(x); }

std::array<double, 7> link_offsets(const Config& cfg) {
  return {cfg.d_bs_m, 0.0, cfg.d_se_m, 0.0, cfg.d_ew_m, 0.0, cfg.d_wf_m};
}

// R <- R * RotZ(q) * RotX(alpha_i), using alpha_i in {+-pi/2} for i < 6 and alpha_7 = 0:
// RotZ(q) RotX(alpha) = [[c, -s ca, s sa], [s, c ca, -c sa], [0, sa, ca]].
inline void post_multiply_joint(Eigen::Matrix3d& r, double q, int i) {
  const double c = std::cos(q);
  const double s = std::sin(q);
  const Eigen::Vector3d x = r.col(0);
  const Eigen::Vector3d y = r.col(1);
  r.col(0) = c * x + s * y;
  if (kCosAlpha[static_cast<std::size_t>(i)] != 0.0) {  // alpha = 0
    r.col(1) = c * y - s * x;
    return;
  }
  const double sa = kSinAlpha[static_cast<std::size_t>(i)];
  r.col(1) = sa * r.col(2);
  r.col(2) = sa * (s * x - c * y);
}

// Frames 0..n (n joints applied): returns rotation and origin of frame n.
void chain(const Config& cfg, const Joints& q, int n, Eigen::Matrix3d& r, Eigen::Vector3d& p) {
  const auto d = link_offsets(cfg);
  r.setIdentity();
  p.setZero();
  for (int i = 0; i < n; ++i) {
    p += r.col(2) * d[static_cast<std::size_t>(i)];
    post_multiply_joint(r, q[i], i);
  }
}

// Rotation of frame n in the base frame.
Eigen::Matrix3d rotation_chain(const Joints& q, int n) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (int i = 0; i < n; ++i) post_multiply_joint(r, q[i], i);
  return r;
}

bool gc_valid(const GlobalConfig& gc) {
  auto ok = [](int g) { return g == 1 || g == -1; };
  return ok(gc.gc2) && ok(gc.gc4) && ok(gc.gc6);
}

// Distance to limits of the arm-angle dependent joints only (all but joint 4).
double psi_joint_limit_distance(const Config& cfg, const Joints& q) {
  double m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kNumJoints; ++i) {
    if (i == 3) continue;
    m = std::min(m, std::min(q[i] - cfg.q_min_rad[i], cfg.q_max_rad[i] - q[i]));
  }
  return m;
}

// Position of psi on an arc, measured from lo in [0, 2 pi).
inline double arc_offset(const ArmAngleInterval& iv, double psi) {
  double d = std::fmod(psi - iv.lo_rad, kTwoPi);
  if (d < 0.0) d += kTwoPi;
  return d;
}

// Position on the arc of a point known to be on it (up to rounding), in [0, width].
inline double offset_on_arc(const ArmAngleInterval& iv, double psi) {
  const double d = arc_offset(iv, psi);
  const double w = iv.width_rad();
  if (d <= w) return d;
  return (d - w) < (kTwoPi - d) ? w : 0.0;
}

// Nearest feasible point and the index of its arc.
bool nearest_point(const ArmAngleIntervals& set, double psi, double& out_psi, int& out_index) {
  if (set.count == 0 || !std::isfinite(psi)) return false;
  psi = wrap_angle_rad(psi);
  const int inside = set.find(psi);
  if (inside >= 0) {
    out_psi = psi;
    out_index = inside;
    return true;
  }
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < set.count; ++i) {
    const ArmAngleInterval& iv = set.interval[static_cast<std::size_t>(i)];
    const double dlo = std::abs(wrap_angle_rad(psi - iv.lo_rad));
    const double dhi = std::abs(wrap_angle_rad(psi - iv.hi_rad));
    if (dlo < best_d) {
      best_d = dlo;
      out_psi = iv.lo_rad;
      out_index = i;
    }
    if (dhi < best_d) {
      best_d = dhi;
      out_psi = iv.hi_rad;
      out_index = i;
    }
  }
  out_psi = wrap_angle_rad(out_psi);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Interval machinery.

// Limit check of one arm-angle dependent joint at (sin psi, cos psi), without trigonometry.
struct JointCheck {
  bool tan = true;
  Eigen::Vector3d num, den;  // tan: q = atan2(num . w, den . w); cos: num is the acos argument
  double clo = 0.0, slo = 0.0, chi = 0.0, shi = 0.0;  // tan: directions of the limits
  bool wide = false;                                  // tan: limit arc wider than pi
  double fmin = 0.0, fmax = 0.0;                      // cos: band of the argument

  bool ok(double s, double c) const {
    if (!tan) {
      const double f = lin(num, s, c);
      return f >= fmin && f <= fmax;
    }
    const double y = lin(num, s, c);
    const double x = lin(den, s, c);
    // cross(a, b) = a.x b.y - a.y b.x for direction vectors (x, y) = (cos-like, sin-like).
    if (!wide) return clo * y - slo * x >= 0.0 && x * shi - y * chi >= 0.0;
    // Outside only in the complementary arc (hi, lo + 2 pi), which is narrower than pi.
    return !(chi * y - shi * x > 0.0 && x * slo - y * clo > 0.0);
  }
};

constexpr int kMaxChecks = 6;
constexpr int kMaxRoots = 24;

// Boundary candidates on the unit circle, each tagged with the checks (joints) it belongs to.
struct Roots {
  std::array<double, kMaxRoots> c, s, key;
  std::array<std::uint8_t, kMaxRoots> owner;
  int n = 0;

  // Pseudo-angle monotone in atan2(s, c), in [-2, 2) for angles in [-pi, pi).
  static double pseudo_angle(double c, double s) {
    double k;
    if (s >= 0.0) {
      k = (c >= 0.0) ? s / (c + s) : 1.0 + (-c) / (-c + s);
    } else {
      k = (c >= 0.0) ? -(-s) / (c - s) : -1.0 - (-c) / (-c - s);
    }
    if (k >= 2.0) k = -2.0;
    return k;
  }

  void push(double cc, double ss, std::uint8_t who) {
    if (n >= kMaxRoots) return;
    const std::size_t i = static_cast<std::size_t>(n++);
    c[i] = cc;
    s[i] = ss;
    key[i] = pseudo_angle(cc, ss);
    owner[i] = who;
  }

  // Roots of a sin + b cos + k = 0 on the unit circle. For a tan-type joint, `check` with the
  // limit direction (cl, sl) keeps only the roots where the joint points along the limit, not
  // opposite to it (singular roots, where num = den = 0, are kept).
  void add_equation(double a, double b, double k, std::uint8_t who, const JointCheck* check,
                    double cl, double sl) {
    const double r2 = a * a + b * b;
    if (!(r2 > 1e-28)) return;  // no dependence on psi: no boundary
    const double disc = r2 - k * k;
    if (disc < 0.0) return;
    const double sq = std::sqrt(disc);
    const double inv = 1.0 / r2;
    auto keep = [&](double cc, double ss) {
      if (check == nullptr) return true;
      return lin(check->num, ss, cc) * sl + lin(check->den, ss, cc) * cl >= -1e-9;
    };
    const double c1 = (-k * b - sq * a) * inv, s1 = (-k * a + sq * b) * inv;
    if (keep(c1, s1)) push(c1, s1, who);
    if (sq > 0.0) {
      const double c2 = (-k * b + sq * a) * inv, s2 = (-k * a - sq * b) * inv;
      if (keep(c2, s2)) push(c2, s2, who);
    }
  }

  // Sorts counter-clockwise from -pi and merges coincident roots (their owners too).
  void sort_and_merge() {
    for (int i = 1; i < n; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      const double kc = c[ui], ks = s[ui], kk = key[ui];
      const std::uint8_t ko = owner[ui];
      int j = i - 1;
      while (j >= 0 && key[static_cast<std::size_t>(j)] > kk) {
        const std::size_t uj = static_cast<std::size_t>(j);
        c[uj + 1] = c[uj];
        s[uj + 1] = s[uj];
        key[uj + 1] = key[uj];
        owner[uj + 1] = owner[uj];
        --j;
      }
      const std::size_t uj1 = static_cast<std::size_t>(j + 1);
      c[uj1] = kc;
      s[uj1] = ks;
      key[uj1] = kk;
      owner[uj1] = ko;
    }
    constexpr double kDup = 1e-14;
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      if (m > 0 && key[ui] - key[static_cast<std::size_t>(m - 1)] < kDup) {
        owner[static_cast<std::size_t>(m - 1)] |= owner[ui];
        continue;
      }
      const std::size_t um = static_cast<std::size_t>(m);
      c[um] = c[ui];
      s[um] = s[ui];
      key[um] = key[ui];
      owner[um] = owner[ui];
      ++m;
    }
    if (m > 1 && key[0] + 4.0 - key[static_cast<std::size_t>(m - 1)] < kDup) {
      owner[0] |= owner[static_cast<std::size_t>(m - 1)];
      --m;
    }
    n = m;
  }
};

inline double angle_of(double c, double s) {
  double a = std::atan2(s, c);
  if (a >= kPi) a = -kPi;
  return a;
}

// Adds [lo, hi] to the output; returns false when out of capacity.
bool emit(ArmAngleIntervals& out, double lo, double hi) {
  if (out.count >= ArmAngleIntervals::kCapacity) return false;
  if (hi <= lo) hi += kTwoPi;
  out.interval[static_cast<std::size_t>(out.count++)] = {lo, hi};
  return true;
}

// Golden-section maximisation of the limit distance on [a, b] (lengths along an arc).
template <class F>
double golden_max(F f, double a, double b, int iters) {
  constexpr double kInvPhi = 0.6180339887498949;
  double x1 = b - kInvPhi * (b - a);
  double x2 = a + kInvPhi * (b - a);
  double f1 = f(x1);
  double f2 = f(x2);
  for (int i = 0; i < iters; ++i) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + kInvPhi * (b - a);
      f2 = f(x2);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - kInvPhi * (b - a);
      f1 = f(x1);
    }
  }
  return f1 > f2 ? x1 : x2;
}

// Arm angle maximising the limit distance of the psi-dependent joints over some arcs of a set
// (all arcs, or only arc `only`): samples spread over the arcs by length, then a golden-section
// refinement around the best sample.
struct Best {
  double psi = 0.0;
  double value = -std::numeric_limits<double>::infinity();
};

Best sample_and_refine(const Config& cfg, const ArmAngleParametrisation& par,
                       const ArmAngleIntervals& set, int only = -1) {
  Best best;
  if (set.count == 0) return best;
  const int first = only >= 0 ? only : 0;
  const int last = only >= 0 ? only + 1 : set.count;
  double total = 0.0;
  for (int i = first; i < last; ++i) total += set.interval[static_cast<std::size_t>(i)].width_rad();
  constexpr int kTotalSamples = 16;
  constexpr int kMinSamplesPerArc = 3;
  int best_arc = first;
  double best_t = 0.0, best_h = 0.0;
  for (int i = first; i < last; ++i) {
    const ArmAngleInterval& iv = set.interval[static_cast<std::size_t>(i)];
    const double w = iv.width_rad();
    const int n = std::max(kMinSamplesPerArc,
                           static_cast<int>(std::lround(kTotalSamples * (total > 0.0 ? w / total : 1.0))));
    const double h = w / n;
    for (int k = 0; k < n; ++k) {
      const double t = (k + 0.5) * h;
      const double v = psi_joint_limit_distance(cfg, joints_at_arm_angle(par, iv.lo_rad + t).q_rad);
      if (v > best.value) {
        best.value = v;
        best_arc = i;
        best_t = t;
        best_h = h;
      }
    }
  }
  const ArmAngleInterval& iv = set.interval[static_cast<std::size_t>(best_arc)];
  auto objective = [&](double t) {
    return psi_joint_limit_distance(cfg, joints_at_arm_angle(par, iv.lo_rad + t).q_rad);
  };
  const double a = std::max(0.0, best_t - best_h);
  const double b = std::min(iv.width_rad(), best_t + best_h);
  const double t = golden_max(objective, a, b, 32);
  const double v = objective(t);
  if (v > best.value) {
    best.value = v;
    best_t = t;
  }
  best.psi = wrap_angle_rad(iv.lo_rad + best_t);
  return best;
}

// Global maximiser of the limit distance over the arcs of `set`: sample_and_refine, then a
// certificate from the closed form: if no arm angle of `set` keeps every joint
// (value + kCertificate_rad) from its limits, the value is the maximum to within that; otherwise
// search again on the arcs that do.
Best maximise_limit_distance(const Config& cfg, const ArmAngleParametrisation& par,
                             const ArmAngleIntervals& set) {
  constexpr double kCertificate_rad = 1e-7;
  Best best = sample_and_refine(cfg, par, set);
  for (int round = 0; round < 16; ++round) {
    const ArmAngleIntervals better_all =
        feasible_arm_angle_intervals(cfg, par, std::max(0.0, best.value + kCertificate_rad));
    ArmAngleIntervals better;
    for (int i = 0; i < better_all.count; ++i) {
      const ArmAngleInterval& b = better_all.interval[static_cast<std::size_t>(i)];
      if (set.full_circle || set.contains(b.lo_rad + 0.5 * b.width_rad())) {
        better.interval[static_cast<std::size_t>(better.count++)] = b;
      }
    }
    better.full_circle = better_all.full_circle && set.full_circle;
    if (better.empty()) break;
    const Best next = sample_and_refine(cfg, par, better);
    if (next.value > best.value) {
      best = next;
    } else {
      break;  // rounding at the level of the certificate
    }
  }
  return best;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const char* to_string(Status status) noexcept {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kInvalidInput:
      return "invalid_input";
    case Status::kOutOfReach:
      return "out_of_reach";
    case Status::kSingular:
      return "singular";
    case Status::kNoFeasibleArmAngle:
      return "no_feasible_arm_angle";
    case Status::kJointLimitViolated:
      return "joint_limit_violated";
  }
  return "unknown";
}

GlobalConfig global_config(const Joints& q_rad) noexcept {
  GlobalConfig gc;
  gc.gc2 = q_rad[1] < 0.0 ? -1 : 1;
  gc.gc4 = q_rad[3] < 0.0 ? -1 : 1;
  gc.gc6 = q_rad[5] < 0.0 ? -1 : 1;
  return gc;
}

double wrap_angle_rad(double angle_rad) noexcept {
  if (!finite(angle_rad)) return std::numeric_limits<double>::quiet_NaN();
  if (angle_rad >= -kPi && angle_rad < kPi) return angle_rad;
  double r = std::fmod(angle_rad + kPi, kTwoPi);
  if (r < 0.0) r += kTwoPi;
  r -= kPi;
  if (r >= kPi) r -= kTwoPi;
  if (r < -kPi) r = -kPi;
  return r;
}

Eigen::Isometry3d forward_kinematics(const Config& config, const Joints& q_rad) noexcept {
  Eigen::Matrix3d r;
  Eigen::Vector3d p;
  chain(config, q_rad, 7, r, p);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = p;
  return t;
}

Eigen::Vector3d elbow_position_m(const Config& config, const Joints& q_rad) noexcept {
  Eigen::Matrix3d r;
  Eigen::Vector3d p;
  chain(config, q_rad, 2, r, p);
  return p + r.col(2) * config.d_se_m;
}

Eigen::Vector3d wrist_position_m(const Config& config, const Joints& q_rad) noexcept {
  Eigen::Matrix3d r;
  Eigen::Vector3d p;
  chain(config, q_rad, 4, r, p);
  return p + r.col(2) * config.d_ew_m;
}

double JointFunction::value_rad(double sin_psi, double cos_psi) const noexcept {
  switch (kind) {
    case JointFunctionKind::kTan:
      return std::atan2(lin(num, sin_psi, cos_psi), lin(den, sin_psi, cos_psi));
    case JointFunctionKind::kCos:
      return sign * std::acos(std::clamp(lin(arg, sin_psi, cos_psi), -1.0, 1.0));
    case JointFunctionKind::kConstant:
      break;
  }
  return constant_rad;
}

ArmAngleParametrisation parametrise(const Config& config, const Eigen::Isometry3d& flange_pose,
                                    GlobalConfig gc) noexcept {
  ArmAngleParametrisation par;
  par.gc = gc;
  const Eigen::Matrix3d r07 = flange_pose.linear();
  const Eigen::Vector3d p = flange_pose.translation();
  if (!gc_valid(gc) || !r07.allFinite() || !p.allFinite()) return par;  // kInvalidInput
  if (!(config.d_se_m > 0.0 && config.d_ew_m > 0.0 && finite(config.d_se_m + config.d_ew_m) &&
        finite(config.d_bs_m) && finite(config.d_wf_m))) {
    return par;
  }
  {
    const Eigen::Vector3d x = r07.col(0), y = r07.col(1), z = r07.col(2);
    constexpr double kTol = 1e-6;
    if (std::abs(x.squaredNorm() - 1.0) > kTol || std::abs(y.squaredNorm() - 1.0) > kTol ||
        std::abs(z.squaredNorm() - 1.0) > kTol || std::abs(x.dot(y)) > kTol ||
        std::abs(x.dot(z)) > kTol || std::abs(y.dot(z)) > kTol || x.cross(y).dot(z) < 0.0) {
      return par;
    }
  }
  const double dse = config.d_se_m;
  const double dew = config.d_ew_m;
  const Eigen::Vector3d xsw =
      p - r07.col(2) * config.d_wf_m - Eigen::Vector3d(0.0, 0.0, config.d_bs_m);
  const double l2 = xsw.squaredNorm();
  const double l = std::sqrt(l2);
  par.shoulder_wrist_m = l;
  if (l > dse + dew + kReachSlack_m) {
    par.status = Status::kOutOfReach;
    return par;
  }
  if (l < kShoulderWristMin_m) {
    par.status = Status::kSingular;
    return par;
  }
  if (l < std::abs(dse - dew) - kReachSlack_m) {
    par.status = Status::kOutOfReach;
    return par;
  }
  const double rxy = std::sqrt(xsw.x() * xsw.x() + xsw.y() * xsw.y());
  if (rxy < kAxisTolerance_m) {
    par.status = Status::kSingular;
    return par;
  }
  const double g2 = gc.gc2, g4 = gc.gc4, g6 = gc.gc6;
  // Elbow.
  const double c4 = std::clamp((l2 - dse * dse - dew * dew) / (2.0 * dse * dew), -1.0, 1.0);
  const double s4 = g4 * std::sqrt(std::max(0.0, 1.0 - c4 * c4));
  const double q4 = std::atan2(s4, c4);
  // Reference arm (q3 = 0): q1o = azimuth of x_sw, q2o = polar angle of x_sw + elbow offset.
  const double c1 = xsw.x() / rxy, s1 = xsw.y() / rxy;
  const double ct = xsw.z() / l, st = rxy / l;
  const double cb = (dse + dew * c4) / l, sb = dew * s4 / l;
  const double c2 = ct * cb - st * sb, s2 = st * cb + ct * sb;
  Eigen::Matrix3d r03o;
  r03o << c1 * c2, c1 * s2, s1,  //
      s1 * c2, s1 * s2, -c1,     //
      -s2, c2, 0.0;
  const Eigen::Vector3d u = xsw / l;
  // As = [u]x R03o, Bs = -[u]x^2 R03o = R03o - Cs, Cs = u u^T R03o, column by column.
  Eigen::Matrix3d as, bs, cs;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d rk = r03o.col(k);
    as.col(k) = u.cross(rk);
    cs.col(k) = u * u.dot(rk);
    bs.col(k) = rk - cs.col(k);
  }
  // R47 = R34^T R03^T R07: entry (i, j) = (X R34.col(i)) . R07.col(j) for X in {As, Bs, Cs};
  // R34 = [[c4, 0, -s4], [s4, 0, c4], [0, -1, 0]]. Only the entries the joints use.
  struct WristEntries {
    double e02, e12, e22, e20, e21;
  };
  auto wrist = [&](const Eigen::Matrix3d& x) {
    const Eigen::Vector3d w0 = c4 * x.col(0) + s4 * x.col(1);
    const Eigen::Vector3d w1 = -x.col(2);
    const Eigen::Vector3d w2 = c4 * x.col(1) - s4 * x.col(0);
    return WristEntries{w0.dot(r07.col(2)), w1.dot(r07.col(2)), w2.dot(r07.col(2)),
                        w2.dot(r07.col(0)), w2.dot(r07.col(1))};
  };
  const WristEntries aw = wrist(as), bw = wrist(bs), cw = wrist(cs);
  auto coef = [](const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, const Eigen::Matrix3d& c,
                 int i, int j, double sgn) {
    return Eigen::Vector3d(sgn * a(i, j), sgn * b(i, j), sgn * c(i, j));
  };
  auto wcoef = [&](double WristEntries::*e, double sgn) {
    return Eigen::Vector3d(sgn * (aw.*e), sgn * (bw.*e), sgn * (cw.*e));
  };
  auto& J = par.joint;
  // R03 = [[c1c2c3 - s1s3, c1s2, c1c2s3 + s1c3], [s1c2c3 + c1s3, s1s2, s1c2s3 - c1c3],
  //        [-s2c3, c2, -s2s3]]
  J[0].kind = JointFunctionKind::kTan;
  J[0].num = coef(as, bs, cs, 1, 1, g2);
  J[0].den = coef(as, bs, cs, 0, 1, g2);
  J[1].kind = JointFunctionKind::kCos;
  J[1].arg = coef(as, bs, cs, 2, 1, 1.0);
  J[1].sign = gc.gc2;
  J[2].kind = JointFunctionKind::kTan;
  J[2].num = coef(as, bs, cs, 2, 2, -g2);
  J[2].den = coef(as, bs, cs, 2, 0, -g2);
  J[3].kind = JointFunctionKind::kConstant;
  J[3].constant_rad = q4;
  // R47 = [[c5c6c7 - s5s7, -c5c6s7 - s5c7, c5s6], [s5c6c7 + c5s7, -s5c6s7 + c5c7, s5s6],
  //        [-s6c7, s6s7, c6]]
  J[4].kind = JointFunctionKind::kTan;
  J[4].num = wcoef(&WristEntries::e12, g6);
  J[4].den = wcoef(&WristEntries::e02, g6);
  J[5].kind = JointFunctionKind::kCos;
  J[5].arg = wcoef(&WristEntries::e22, 1.0);
  J[5].sign = gc.gc6;
  J[6].kind = JointFunctionKind::kTan;
  J[6].num = wcoef(&WristEntries::e21, g6);
  J[6].den = wcoef(&WristEntries::e20, -g6);
  par.shoulder_a = as;
  par.shoulder_b = bs;
  par.shoulder_c = cs;
  par.shoulder_wrist_unit = u;
  par.status = Status::kOk;
  return par;
}

ArmAngleJoints joints_at_arm_angle(const ArmAngleParametrisation& par, double psi_rad) noexcept {
  ArmAngleJoints out;
  out.status = par.status;
  if (par.status != Status::kOk) return out;
  if (!finite(psi_rad)) {
    out.status = Status::kInvalidInput;
    return out;
  }
  const double s = std::sin(psi_rad);
  const double c = std::cos(psi_rad);
  const auto& J = par.joint;
  const double n1 = lin(J[0].num, s, c), d1 = lin(J[0].den, s, c);
  const double n3 = lin(J[2].num, s, c), d3 = lin(J[2].den, s, c);
  const double n5 = lin(J[4].num, s, c), d5 = lin(J[4].den, s, c);
  const double n7 = lin(J[6].num, s, c), d7 = lin(J[6].den, s, c);
  const double abs_s2 = std::sqrt(n1 * n1 + d1 * d1);
  const double abs_s6 = std::sqrt(n5 * n5 + d5 * d5);
  Joints& q = out.q_rad;
  q[0] = std::atan2(n1, d1);
  q[1] = std::atan2(J[1].sign * abs_s2, lin(J[1].arg, s, c));
  q[2] = std::atan2(n3, d3);
  q[3] = J[3].constant_rad;
  q[4] = std::atan2(n5, d5);
  q[5] = std::atan2(J[5].sign * abs_s6, lin(J[5].arg, s, c));
  q[6] = std::atan2(n7, d7);
  out.status = (abs_s2 < kSingularSinTolerance || abs_s6 < kSingularSinTolerance)
                   ? Status::kSingular
                   : Status::kOk;
  return out;
}

ArmAngleJoints ik_at_arm_angle(const Config& config, const Eigen::Isometry3d& flange_pose,
                               GlobalConfig gc, double psi_rad) noexcept {
  const ArmAngleParametrisation par = parametrise(config, flange_pose, gc);
  ArmAngleJoints out = joints_at_arm_angle(par, psi_rad);
  if (out.status == Status::kOk && !within_limits(config, out.q_rad)) {
    out.status = Status::kJointLimitViolated;
  }
  return out;
}

double closest_arm_angle_rad(const ArmAngleParametrisation& param, const Joints& q_rad) noexcept {
  const Eigen::Matrix3d r03 = rotation_chain(q_rad, 3);
  const double a = param.shoulder_a.cwiseProduct(r03).sum();
  const double b = param.shoulder_b.cwiseProduct(r03).sum();
  return angle_of(b, a);
}

std::optional<double> arm_angle_towards_rad(const ArmAngleParametrisation& param,
                                            const Eigen::Vector3d& direction) noexcept {
  if (param.status != Status::kOk || !direction.allFinite()) return std::nullopt;
  const double n = direction.norm();
  if (!(n > 0.0)) return std::nullopt;
  // Upper-arm direction R03(psi) y = As_y sin + Bs_y cos + Cs_y; As_y, Bs_y span the elbow circle.
  const double a = param.shoulder_a.col(1).dot(direction) / n;
  const double b = param.shoulder_b.col(1).dot(direction) / n;
  if (std::hypot(a, b) < 1e-9) return std::nullopt;
  return angle_of(b, a);
}

ArmAngle arm_angle(const Config& config, const Joints& q_rad) noexcept {
  ArmAngle out;
  if (!q_rad.allFinite()) return out;
  const ArmAngleParametrisation par =
      parametrise(config, forward_kinematics(config, q_rad), global_config(q_rad));
  out.status = par.status;
  if (par.status == Status::kOk) out.psi_rad = closest_arm_angle_rad(par, q_rad);
  return out;
}

bool ArmAngleInterval::contains(double psi_rad) const noexcept {
  if (!finite(psi_rad)) return false;
  constexpr double kBoundaryTol_rad = 1e-12;  // boundaries belong, whatever the wrap rounding
  const double d = arc_offset(*this, psi_rad);
  return d <= width_rad() + kBoundaryTol_rad || d >= kTwoPi - kBoundaryTol_rad;
}

bool ArmAngleIntervals::contains(double psi_rad) const noexcept { return find(psi_rad) >= 0; }

int ArmAngleIntervals::find(double psi_rad) const noexcept {
  if (!finite(psi_rad)) return -1;
  if (full_circle) return count > 0 ? 0 : -1;
  for (int i = 0; i < count; ++i) {
    if (interval[static_cast<std::size_t>(i)].contains(psi_rad)) return i;
  }
  return -1;
}

std::optional<double> ArmAngleIntervals::nearest(double psi_rad) const noexcept {
  double psi = 0.0;
  int index = -1;
  if (!nearest_point(*this, psi_rad, psi, index)) return std::nullopt;
  return psi;
}

ArmAngleIntervals feasible_arm_angle_intervals(const Config& config,
                                               const ArmAngleParametrisation& param,
                                               double margin_rad) noexcept {
  ArmAngleIntervals out;
  if (param.status != Status::kOk || !(margin_rad >= 0.0) || !finite(margin_rad)) return out;
  const double q4 = param.joint[3].constant_rad;
  if (!(q4 >= config.q_min_rad[3] && q4 <= config.q_max_rad[3])) return out;

  std::array<JointCheck, kMaxChecks> checks;
  int nchecks = 0;
  Roots roots;
  for (int j = 0; j < kNumJoints; ++j) {
    if (j == 3) continue;
    const JointFunction& f = param.joint[static_cast<std::size_t>(j)];
    const double lo = config.q_min_rad[j] + margin_rad;
    const double hi = config.q_max_rad[j] - margin_rad;
    if (!(lo <= hi)) return out;
    const std::uint8_t who = static_cast<std::uint8_t>(1u << nchecks);
    JointCheck& t = checks[static_cast<std::size_t>(nchecks)];
    if (f.kind == JointFunctionKind::kTan) {
      if (hi - lo >= kTwoPi) continue;  // no constraint
      t.tan = true;
      t.num = f.num;
      t.den = f.den;
      t.chi = std::cos(hi);
      t.shi = std::sin(hi);
      if (lo == -hi) {  // symmetric limits (the R800's): one sincos
        t.clo = t.chi;
        t.slo = -t.shi;
      } else {
        t.clo = std::cos(lo);
        t.slo = std::sin(lo);
      }
      t.wide = hi - lo > kPi;
      ++nchecks;
      // q = lambda (or lambda + pi)  <=>  num cos(lambda) - den sin(lambda) = 0.
      const Eigen::Vector3d e_lo = f.num * t.clo - f.den * t.slo;
      const Eigen::Vector3d e_hi = f.num * t.chi - f.den * t.shi;
      roots.add_equation(e_lo[0], e_lo[1], e_lo[2], who, &t, t.clo, t.slo);
      roots.add_equation(e_hi[0], e_hi[1], e_hi[2], who, &t, t.chi, t.shi);
    } else if (f.kind == JointFunctionKind::kCos) {
      // q = sign * acos(f) in [lo, hi]  <=>  acos(f) in [tlo, thi]  <=>  f in [cos thi, cos tlo].
      const double tlo = f.sign > 0 ? std::max(lo, 0.0) : std::max(-hi, 0.0);
      const double thi = f.sign > 0 ? std::min(hi, kPi) : std::min(-lo, kPi);
      if (tlo > thi) return out;
      t.tan = false;
      t.num = f.arg;
      t.fmin = thi >= kPi ? -std::numeric_limits<double>::infinity() : std::cos(thi);
      t.fmax = tlo <= 0.0 ? std::numeric_limits<double>::infinity() : std::cos(tlo);
      ++nchecks;
      if (finite(t.fmin)) roots.add_equation(f.arg[0], f.arg[1], f.arg[2] - t.fmin, who, nullptr, 0, 0);
      if (finite(t.fmax)) roots.add_equation(f.arg[0], f.arg[1], f.arg[2] - t.fmax, who, nullptr, 0, 0);
    }
  }
  auto all_ok = [&](double s, double c) {
    for (int i = 0; i < nchecks; ++i) {
      if (!checks[static_cast<std::size_t>(i)].ok(s, c)) return false;
    }
    return true;
  };
  roots.sort_and_merge();
  const int n = roots.n;
  auto set_full = [&]() {
    out.count = 1;
    out.full_circle = true;
    out.interval[0] = {-kPi, kPi};
  };
  if (n == 0) {
    if (all_ok(0.0, 1.0)) set_full();
    return out;
  }
  // Feasibility of segment i (root i counter-clockwise to root i+1), at its midpoint. Across
  // root i only the joints owning it change state, so only those are re-checked.
  std::array<bool, kMaxRoots> seg;
  std::uint8_t bad = 0;  // bit k: check k fails on the current segment
  for (int i = 0; i < n; ++i) {
    const std::size_t a = static_cast<std::size_t>(i);
    const std::size_t b = static_cast<std::size_t>((i + 1) % n);
    double mc, ms;
    if (n == 1) {
      mc = -roots.c[a];
      ms = -roots.s[a];
    } else {
      const double cr = roots.c[a] * roots.s[b] - roots.s[a] * roots.c[b];
      const double sc = roots.c[a] + roots.c[b];
      const double ss = roots.s[a] + roots.s[b];
      const double nn = sc * sc + ss * ss;
      if (nn < 1e-8) {  // (nearly) antipodal: a quarter turn on from root a
        mc = -roots.s[a];
        ms = roots.c[a];
      } else {
        const double inv = (cr >= 0.0 ? 1.0 : -1.0) / std::sqrt(nn);
        mc = sc * inv;
        ms = ss * inv;
      }
    }
    const std::uint8_t recheck =
        i == 0 ? static_cast<std::uint8_t>((1u << nchecks) - 1u) : roots.owner[a];
    for (int kk = 0; kk < nchecks; ++kk) {
      const std::uint8_t bit = static_cast<std::uint8_t>(1u << kk);
      if ((recheck & bit) == 0) continue;
      if (checks[static_cast<std::size_t>(kk)].ok(ms, mc)) {
        bad = static_cast<std::uint8_t>(bad & ~bit);
      } else {
        bad = static_cast<std::uint8_t>(bad | bit);
      }
    }
    seg[a] = bad == 0;
  }
  int k0 = -1;
  for (int i = 0; i < n; ++i) {
    if (!seg[static_cast<std::size_t>(i)]) {
      k0 = i;
      break;
    }
  }
  if (k0 < 0) {
    set_full();
    return out;
  }
  int start = -1;
  for (int t = 1; t <= n; ++t) {
    const int i = (k0 + t) % n;
    const std::size_t ui = static_cast<std::size_t>(i);
    if (seg[ui] && start < 0) start = i;
    if (!seg[ui] && start >= 0) {
      const std::size_t us = static_cast<std::size_t>(start);
      if (!emit(out, angle_of(roots.c[us], roots.s[us]), angle_of(roots.c[ui], roots.s[ui]))) {
        break;
      }
      start = -1;
    }
  }
  // Sort by lo.
  for (int i = 1; i < out.count; ++i) {
    const ArmAngleInterval key = out.interval[static_cast<std::size_t>(i)];
    int j = i - 1;
    while (j >= 0 && out.interval[static_cast<std::size_t>(j)].lo_rad > key.lo_rad) {
      out.interval[static_cast<std::size_t>(j + 1)] = out.interval[static_cast<std::size_t>(j)];
      --j;
    }
    out.interval[static_cast<std::size_t>(j + 1)] = key;
  }
  return out;
}

double limit_distance_rad(const Config& config, const Joints& q_rad) noexcept {
  return std::min((q_rad - config.q_min_rad).minCoeff(), (config.q_max_rad - q_rad).minCoeff());
}

bool within_limits(const Config& config, const Joints& q_rad, double margin_rad) noexcept {
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q_rad[i] >= config.q_min_rad[i] + margin_rad && q_rad[i] <= config.q_max_rad[i] - margin_rad)) {
      return false;
    }
  }
  return true;
}

SolveResult solve(const Config& config, const Eigen::Isometry3d& flange_pose,
                  const SolveOptions& options) noexcept {
  SolveResult res;
  GlobalConfig gc;
  if (options.gc) {
    gc = *options.gc;
  } else if (options.previous_joints_rad) {
    gc = global_config(*options.previous_joints_rad);
  }
  res.gc = gc;
  const double margin = config.limit_margin_rad;
  if (!(margin >= 0.0) || !finite(margin) || !finite(options.max_arm_angle_step_rad)) return res;

  const ArmAngleParametrisation par = parametrise(config, flange_pose, gc);
  if (par.status != Status::kOk) {
    res.status = par.status;
    return res;
  }
  const double q4 = par.joint[3].constant_rad;
  if (!(q4 >= config.q_min_rad[3] && q4 <= config.q_max_rad[3])) {
    res.status = Status::kNoFeasibleArmAngle;
    return res;
  }

  // Continuity seed.
  std::optional<double> seed;
  if (options.previous_joints_rad) {
    if (!options.previous_joints_rad->allFinite()) return res;
    seed = closest_arm_angle_rad(par, *options.previous_joints_rad);
  } else if (options.previous_arm_angle_rad) {
    if (!finite(*options.previous_arm_angle_rad)) return res;
    seed = wrap_angle_rad(*options.previous_arm_angle_rad);
  }
  // Preference.
  std::optional<double> pref;
  if (options.preferred_elbow_direction) {
    pref = arm_angle_towards_rad(par, *options.preferred_elbow_direction);
  }
  if (!pref && options.preferred_arm_angle_rad && finite(*options.preferred_arm_angle_rad)) {
    pref = wrap_angle_rad(*options.preferred_arm_angle_rad);
  }
  const double max_step = std::max(0.0, options.max_arm_angle_step_rad);

  double psi = 0.0;
  std::optional<Joints> q_at_psi;  // joints already evaluated at psi
  if (seed) {
    const bool wants_move = pref && max_step > 0.0 && wrap_angle_rad(*pref - *seed) != 0.0;
    bool seed_in_margin = false;
    ArmAngleIntervals soft_in_arc;  // margin arcs on the hard arc of the seed
    if (!wants_move) {
      const ArmAngleJoints at_seed = joints_at_arm_angle(par, *seed);
      seed_in_margin = at_seed.status == Status::kOk &&
                       psi_joint_limit_distance(config, at_seed.q_rad) >= margin;
      if (seed_in_margin) q_at_psi = at_seed.q_rad;  // fast path: the seed keeps the margin
    } else {
      soft_in_arc = feasible_arm_angle_intervals(config, par, margin);
      seed_in_margin = soft_in_arc.contains(*seed);
    }
    if (q_at_psi) {
      psi = *seed;
    } else {
      ArmAngleInterval hard_arc{};
      bool have_hard_arc = false;
      double start = *seed;
      if (!seed_in_margin) {
        soft_in_arc = ArmAngleIntervals{};
        const ArmAngleIntervals hard = feasible_arm_angle_intervals(config, par, 0.0);
        if (hard.empty()) {
          res.status = Status::kNoFeasibleArmAngle;
          return res;
        }
        int arc = 0;
        nearest_point(hard, *seed, start, arc);
        hard_arc = hard.interval[static_cast<std::size_t>(arc)];
        have_hard_arc = true;
        const ArmAngleIntervals soft = feasible_arm_angle_intervals(config, par, margin);
        for (int i = 0; i < soft.count; ++i) {
          const ArmAngleInterval& sv = soft.interval[static_cast<std::size_t>(i)];
          if (hard.full_circle || hard_arc.contains(sv.lo_rad + 0.5 * sv.width_rad())) {
            soft_in_arc.interval[static_cast<std::size_t>(soft_in_arc.count++)] = sv;
          }
        }
        soft_in_arc.full_circle = soft.full_circle;
      }
      if (!soft_in_arc.empty()) {
        double base = 0.0;
        int ja = 0;
        nearest_point(soft_in_arc, start, base, ja);
        psi = base;
        if (pref && max_step > 0.0) {
          // Towards the point of the margin arc nearest to pref, along that arc.
          const ArmAngleInterval jv = soft_in_arc.interval[static_cast<std::size_t>(ja)];
          double delta;
          if (soft_in_arc.full_circle) {
            delta = wrap_angle_rad(*pref - base);
          } else {
            ArmAngleIntervals one;
            one.count = 1;
            one.interval[0] = jv;
            delta = offset_on_arc(jv, *one.nearest(*pref)) - offset_on_arc(jv, base);
          }
          psi = wrap_angle_rad(base + std::clamp(delta, -max_step, max_step));
        }
      } else if (have_hard_arc) {
        ArmAngleIntervals one;
        one.count = 1;
        one.interval[0] = hard_arc;
        one.full_circle = hard_arc.width_rad() >= kTwoPi;
        psi = maximise_limit_distance(config, par, one).psi;
      } else {
        psi = *seed;  // the seed met the margin but no margin arc was found: rounding; keep it
      }
    }
  } else {
    const ArmAngleIntervals hard = feasible_arm_angle_intervals(config, par, 0.0);
    if (hard.empty()) {
      res.status = Status::kNoFeasibleArmAngle;
      return res;
    }
    std::optional<double> pick;
    if (pref) pick = feasible_arm_angle_intervals(config, par, margin).nearest(*pref);
    if (!pick) pick = maximise_limit_distance(config, par, hard).psi;
    psi = *pick;
  }

  ArmAngleJoints j;
  if (q_at_psi) {
    j.status = Status::kOk;
    j.q_rad = *q_at_psi;
  } else {
    j = joints_at_arm_angle(par, psi);
  }
  if (j.status != Status::kOk) {
    res.status = j.status;
    return res;
  }
  // Boundary rounding: clamp joints a hair outside a limit onto it; anything more is a refusal.
  for (int i = 0; i < kNumJoints; ++i) {
    double& qi = j.q_rad[i];
    if (qi < config.q_min_rad[i]) {
      if (qi < config.q_min_rad[i] - kLimitRoundingSlack_rad) {
        res.status = Status::kNoFeasibleArmAngle;
        return res;
      }
      qi = config.q_min_rad[i];
    } else if (qi > config.q_max_rad[i]) {
      if (qi > config.q_max_rad[i] + kLimitRoundingSlack_rad) {
        res.status = Status::kNoFeasibleArmAngle;
        return res;
      }
      qi = config.q_max_rad[i];
    }
  }
  res.status = Status::kOk;
  res.q_rad = j.q_rad;
  res.arm_angle_rad = wrap_angle_rad(psi);
  res.min_limit_distance_rad = limit_distance_rad(config, j.q_rad);
  res.margin_met = res.min_limit_distance_rad >= margin;
  res.arm_angle_step_rad = seed ? wrap_angle_rad(psi - *seed) : 0.0;
  return res;
}

ClampResult clamp_to_position_limits(const Config& config, const Joints& q_rad) noexcept {
  ClampResult out;
  for (int i = 0; i < kNumJoints; ++i) {
    double q = q_rad[i];
    if (q < config.q_min_rad[i]) {
      q = config.q_min_rad[i];
      out.clamped_mask = static_cast<std::uint8_t>(out.clamped_mask | (1u << i));
    } else if (q > config.q_max_rad[i]) {
      q = config.q_max_rad[i];
      out.clamped_mask = static_cast<std::uint8_t>(out.clamped_mask | (1u << i));
    }
    out.q_rad[i] = q;
  }
  return out;
}

StepGuardResult guard_step(const Config& config, const Joints& q_prev_rad, const Joints& q_new_rad,
                           double dt_s) noexcept {
  StepGuardResult out;
  out.q_rad = q_prev_rad;
  if (!(dt_s > 0.0) || !finite(dt_s) || !q_prev_rad.allFinite()) {
    out.invalid_input = true;
    out.velocity_limited_mask = 0x7f;
    return out;
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const std::uint8_t bit = static_cast<std::uint8_t>(1u << i);
    double target = q_new_rad[i];
    if (!finite(target)) {
      out.invalid_input = true;
      out.velocity_limited_mask = static_cast<std::uint8_t>(out.velocity_limited_mask | bit);
      continue;  // hold
    }
    if (target < config.q_min_rad[i]) {
      target = config.q_min_rad[i];
      out.position_limited_mask = static_cast<std::uint8_t>(out.position_limited_mask | bit);
    } else if (target > config.q_max_rad[i]) {
      target = config.q_max_rad[i];
      out.position_limited_mask = static_cast<std::uint8_t>(out.position_limited_mask | bit);
    }
    const double max_step = config.qd_max_rad_s[i] * dt_s;
    const double step = target - q_prev_rad[i];
    if (step > max_step) {
      out.q_rad[i] = q_prev_rad[i] + max_step;
      out.velocity_limited_mask = static_cast<std::uint8_t>(out.velocity_limited_mask | bit);
    } else if (step < -max_step) {
      out.q_rad[i] = q_prev_rad[i] - max_step;
      out.velocity_limited_mask = static_cast<std::uint8_t>(out.velocity_limited_mask | bit);
    } else {
      out.q_rad[i] = target;
    }
  }
  out.position_limit_hit = out.position_limited_mask != 0;
  return out;
}

}  // namespace laprob::iiwa7
