#include "laprob/common/iiwa7.hpp"

#include "laprob/common/detail/chain_trig.hpp"
#include "laprob/common/detail/fast_math.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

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

// sin(alpha_i) of the DH table, exact (cos(alpha_i) = 0 but for alpha_7 = 0).
constexpr std::array<double, 7> kSinAlpha = {-1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 0.0};

LAPROB_ALWAYS_INLINE double lin(const Eigen::Vector3d& k, double s, double c) { return k[0] * s + k[1] * c + k[2]; }

LAPROB_ALWAYS_INLINE bool finite(double x) { return std::isfinite(x); }

// atan2 and sincos for the per-cycle paths (~60 x86 instructions each against libm's ~150 and
// ~135, within ~2.5 ulp): laprob/common/detail/fast_math.hpp.
using ::laprob::detail::fast_atan2;
using ::laprob::detail::fast_atan2_2;
using ::laprob::detail::fast_cos;
using ::laprob::detail::fast_sincos;
using ::laprob::detail::fast_sincos_2;

// fast_sincos of q[0..N), two at a time.
template <int N>
inline void sincos_n(const Joints& q, double* s, double* c) {
  int i = 0;
  for (; i + 1 < N; i += 2) fast_sincos_2(q[i], q[i + 1], s[i], c[i], s[i + 1], c[i + 1]);
  if (i < N) fast_sincos(q[i], s[i], c[i]);
}

// Small scalar 3-vectors: the hot paths below are written without Eigen expression temporaries.
struct V3 {
  double x, y, z;
};
LAPROB_ALWAYS_INLINE V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
LAPROB_ALWAYS_INLINE V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
LAPROB_ALWAYS_INLINE V3 operator*(double k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
LAPROB_ALWAYS_INLINE double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
LAPROB_ALWAYS_INLINE V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// The arm-angle parametrisation as solve uses it, in plain arrays and without the zero-initialised
// public struct (`expand` fills that for parametrise): build_reference sets everything but the
// joint coefficient triples num, den, arg, which complete_param adds (solve skips them while the
// seed keeps the margin: joints_at_direct evaluates one arm angle from the reference alone).
struct FastParam {
  Status status;
  GlobalConfig gc;
  double l;                     // |x_sw|
  double q4;                    // the elbow
  V3 u;                         // shoulder -> wrist unit vector
  std::array<double, 3> v;      // u . R03o.col(k): Cs = u v^T, Bs = R03o - Cs
  std::array<double, 9> as, bs;  // As, Bs, column-major
  std::array<std::array<double, 3>, 4> num, den;  // joints 1, 3, 5, 7: atan2(num . w, den . w)
  std::array<std::array<double, 3>, 2> arg;       // joints 2, 6: sign * acos(arg . w)
  std::array<double, 2> sign;                     // gc2, gc6
  // What the joint coefficients are built from (build_reference), for complete_param and for
  // evaluating the joints at one arm angle without them (joints_at_direct).
  double c4, s4;      // cos, sin of the elbow
  V3 r0, r1, r2;      // columns of the reference shoulder R03o
  const double* r07;  // the flange pose's 4x4 matrix, column-major (valid during the call)
};

LAPROB_ALWAYS_INLINE double lin3(const std::array<double, 3>& k, double s, double c) {
  return k[0] * s + k[1] * c + k[2];
}

// Uniform access to the joint functions of either parametrisation (tan joint t = 0..3 is joint
// 2t + 1, cos joint k = 0..1 is joint 4k + 2).
inline double tan_num(const FastParam& p, int t, double s, double c) {
  return lin3(p.num[static_cast<std::size_t>(t)], s, c);
}
inline double tan_den(const FastParam& p, int t, double s, double c) {
  return lin3(p.den[static_cast<std::size_t>(t)], s, c);
}
inline double cos_arg(const FastParam& p, int k, double s, double c) {
  return lin3(p.arg[static_cast<std::size_t>(k)], s, c);
}
inline double cos_sign(const FastParam& p, int k) { return p.sign[static_cast<std::size_t>(k)]; }
inline double elbow(const FastParam& p) { return p.q4; }
inline const double* shoulder_a_data(const FastParam& p) { return p.as.data(); }
inline const double* shoulder_b_data(const FastParam& p) { return p.bs.data(); }

inline double tan_num(const ArmAngleParametrisation& p, int t, double s, double c) {
  return lin(p.joint[static_cast<std::size_t>(2 * t)].num, s, c);
}
inline double tan_den(const ArmAngleParametrisation& p, int t, double s, double c) {
  return lin(p.joint[static_cast<std::size_t>(2 * t)].den, s, c);
}
inline double cos_arg(const ArmAngleParametrisation& p, int k, double s, double c) {
  return lin(p.joint[static_cast<std::size_t>(4 * k + 1)].arg, s, c);
}
inline double cos_sign(const ArmAngleParametrisation& p, int k) {
  return p.joint[static_cast<std::size_t>(4 * k + 1)].sign;
}
inline double elbow(const ArmAngleParametrisation& p) { return p.joint[3].constant_rad; }
inline const double* shoulder_a_data(const ArmAngleParametrisation& p) { return p.shoulder_a.data(); }
inline const double* shoulder_b_data(const ArmAngleParametrisation& p) { return p.shoulder_b.data(); }

// Joints of a parametrisation (status kOk) at the arm angle with sine s and cosine c: kOk, or
// kSingular when q2 or q6 is within kSingularSinTolerance of 0 (the joints are filled anyway).
template <class P>
inline Status joints_at(const P& par, double s, double c, Joints& q) {
  const double n1 = tan_num(par, 0, s, c), d1 = tan_den(par, 0, s, c);
  const double n3 = tan_num(par, 1, s, c), d3 = tan_den(par, 1, s, c);
  const double n5 = tan_num(par, 2, s, c), d5 = tan_den(par, 2, s, c);
  const double n7 = tan_num(par, 3, s, c), d7 = tan_den(par, 3, s, c);
  const double abs_s2 = std::sqrt(n1 * n1 + d1 * d1);
  const double abs_s6 = std::sqrt(n5 * n5 + d5 * d5);
  q[0] = fast_atan2(n1, d1);
  q[1] = fast_atan2(cos_sign(par, 0) * abs_s2, cos_arg(par, 0, s, c));
  q[2] = fast_atan2(n3, d3);
  q[3] = elbow(par);
  q[4] = fast_atan2(n5, d5);
  q[5] = fast_atan2(cos_sign(par, 1) * abs_s6, cos_arg(par, 1, s, c));
  q[6] = fast_atan2(n7, d7);
  return (abs_s2 < kSingularSinTolerance || abs_s6 < kSingularSinTolerance) ? Status::kSingular
                                                                            : Status::kOk;
}

// Frobenius projection of the shoulder orientation R03(q) of joints q onto the circle
// R03(psi) = As sin psi + Bs cos psi + Cs: returns (a, b) = (<As, R03(q)>, <Bs, R03(q)>), so that
// the closest arm angle is atan2(a, b).
template <class P>
inline void shoulder_projection(const P& par, const Joints& q, double& a, double& b) {
  double c1, s1, c2, s2, c3, s3;
  fast_sincos_2(q[0], q[1], s1, c1, s2, c2);
  fast_sincos(q[2], s3, c3);
  // R03 = [[c1c2c3 - s1s3, c1s2, c1c2s3 + s1c3], [s1c2c3 + c1s3, s1s2, s1c2s3 - c1c3],
  //        [-s2c3, c2, -s2s3]], column-major like the coefficient matrices.
  const double c1c2 = c1 * c2, s1c2 = s1 * c2;
  const double r0 = c1c2 * c3 - s1 * s3, r1 = s1c2 * c3 + c1 * s3, r2 = -s2 * c3;
  const double r3 = c1 * s2, r4 = s1 * s2, r5 = c2;
  const double r6 = c1c2 * s3 + s1 * c3, r7 = s1c2 * s3 - c1 * c3, r8 = -s2 * s3;
  const double* pa = shoulder_a_data(par);
  const double* pb = shoulder_b_data(par);
  a = (pa[0] * r0 + pa[1] * r1 + pa[2] * r2) + (pa[3] * r3 + pa[4] * r4 + pa[5] * r5) +
      (pa[6] * r6 + pa[7] * r7 + pa[8] * r8);
  b = (pb[0] * r0 + pb[1] * r1 + pb[2] * r2) + (pb[3] * r3 + pb[4] * r4 + pb[5] * r5) +
      (pb[6] * r6 + pb[7] * r7 + pb[8] * r8);
}

std::array<double, 7> link_offsets(const Config& cfg) {
  return {cfg.d_bs_m, 0.0, cfg.d_se_m, 0.0, cfg.d_ew_m, 0.0, cfg.d_wf_m};
}

// Frames 0..N (N joints applied): rotation columns x, y, z and origin p of frame N, from
// T(i-1,i) = RotZ(q_i) TransZ(d_i) RotX(alpha_i) with alpha_i = -+pi/2 for i < 7, alpha_7 = 0:
// RotZ(q) RotX(alpha) = [[c, -s ca, s sa], [s, c ca, -c sa], [0, sa, ca]]. Unrolled per joint, so
// that the +-1 and 0 entries of the DH table cost nothing; d_i = 0 for the even joints (A2, A4, A6).
struct Frame {
  V3 x, y, z, p;
};

LAPROB_ALWAYS_INLINE V3 neg(V3 a) { return {-a.x, -a.y, -a.z}; }

template <int I>
inline void apply_joint(Frame& f, const std::array<double, 7>& d, double s, double c) {
  if constexpr (I == 0) {
    // From the identity, alpha_1 = -pi/2.
    f.p = {0.0, 0.0, d[0]};
    f.x = {c, s, 0.0};
    f.y = {0.0, 0.0, -1.0};
    f.z = {-s, c, 0.0};
  } else {
    if constexpr (I % 2 == 0) f.p = f.p + d[I] * f.z;
    const V3 x = f.x, y = f.y;
    f.x = c * x + s * y;
    if constexpr (I == 6) {  // alpha = 0
      f.y = c * y - s * x;
    } else if constexpr (kSinAlpha[I] > 0.0) {
      f.y = f.z;
      f.z = s * x - c * y;
    } else {
      f.y = neg(f.z);
      f.z = c * y - s * x;
    }
  }
}

template <int... I>
inline Frame chain_sc(const Config& cfg, const double* s, const double* c, std::integer_sequence<int, I...>) {
  const std::array<double, 7> d = link_offsets(cfg);
  Frame f;
  (apply_joint<I>(f, d, s[I], c[I]), ...);
  return f;
}

template <int N, int... I>
inline Frame chain_impl(const Config& cfg, const Joints& q, std::integer_sequence<int, I...> seq) {
  std::array<double, N> s, c;
  sincos_n<N>(q, s.data(), c.data());
  return chain_sc(cfg, s.data(), c.data(), seq);
}

// Frame N (N joints applied) of joints q.
template <int N>
inline Frame chain(const Config& cfg, const Joints& q) {
  return chain_impl<N>(cfg, q, std::make_integer_sequence<int, N>{});
}

// The flange frame as an isometry.
inline Eigen::Isometry3d to_isometry(const Frame& f) {
  Eigen::Isometry3d t;
  double* m = t.matrix().data();  // column-major
  m[0] = f.x.x;
  m[1] = f.x.y;
  m[2] = f.x.z;
  m[3] = 0.0;
  m[4] = f.y.x;
  m[5] = f.y.y;
  m[6] = f.y.z;
  m[7] = 0.0;
  m[8] = f.z.x;
  m[9] = f.z.y;
  m[10] = f.z.z;
  m[11] = 0.0;
  m[12] = f.p.x;
  m[13] = f.p.y;
  m[14] = f.p.z;
  m[15] = 1.0;
  return t;
}

inline Eigen::Vector3d to_eigen(V3 v) { return Eigen::Vector3d(v.x, v.y, v.z); }

bool gc_valid(const GlobalConfig& gc) {
  auto ok = [](int g) { return g == 1 || g == -1; };
  return ok(gc.gc2) && ok(gc.gc4) && ok(gc.gc6);
}

// Distance to limits of the arm-angle dependent joints only (all but joint 4).
LAPROB_ALWAYS_INLINE double psi_joint_limit_distance(const Config& cfg, const Joints& q) {
  double m = std::numeric_limits<double>::infinity();
  for (const int i : {0, 1, 2, 4, 5, 6}) m = std::min(m, std::min(q[i] - cfg.q_min_rad[i], cfg.q_max_rad[i] - q[i]));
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
  std::array<double, 3> num, den;  // tan: q = atan2(num . w, den . w); cos: num is the acos argument
  double clo = 0.0, slo = 0.0, chi = 0.0, shi = 0.0;  // tan: directions of the limits
  bool wide = false;                                  // tan: limit arc wider than pi
  double fmin = 0.0, fmax = 0.0;                      // cos: band of the argument

  bool ok(double s, double c) const {
    if (!tan) {
      const double f = lin3(num, s, c);
      return f >= fmin && f <= fmax;
    }
    const double y = lin3(num, s, c);
    const double x = lin3(den, s, c);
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
      return lin3(check->num, ss, cc) * sl + lin3(check->den, ss, cc) * cl >= -1e-9;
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
  double a = fast_atan2(s, c);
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

struct Best {
  double psi = 0.0;
  double value = -std::numeric_limits<double>::infinity();
};

template <class P>
ArmAngleIntervals compute_intervals(const Config& config, const P& param, double margin_rad,
                                    unsigned joint_mask);

// Limit distance of the arm-angle dependent joints at arm angle psi.
template <class P>
double psi_distance_at(const Config& cfg, const P& par, double psi) {
  double s, c;
  fast_sincos(psi, s, c);
  Joints q;
  joints_at(par, s, c, q);
  return psi_joint_limit_distance(cfg, q);
}

// Arm angle maximising the limit distance of the psi-dependent joints over some arcs of a set
// (all arcs, or only arc `only`): samples spread over the arcs by length, then a golden-section
// refinement around the best sample.
template <class P>
Best sample_and_refine(const Config& cfg, const P& par, const ArmAngleIntervals& set,
                       int only = -1) {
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
      const double v = psi_distance_at(cfg, par, iv.lo_rad + t);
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
    return psi_distance_at(cfg, par, iv.lo_rad + t);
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
template <class P>
Best maximise_limit_distance(const Config& cfg, const P& par, const ArmAngleIntervals& set) {
  constexpr double kCertificate_rad = 1e-7;
  Best best = sample_and_refine(cfg, par, set);
  for (int round = 0; round < 16; ++round) {
    const ArmAngleIntervals better_all =
        compute_intervals(cfg, par, std::max(0.0, best.value + kCertificate_rad), 0x7fu);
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

// One joint function of either parametrisation: pointers to its coefficient triples (sin, cos, 1).
struct JointView {
  JointFunctionKind kind;
  const double* num;  // kTan
  const double* den;  // kTan
  const double* arg;  // kCos
  double sign;        // kCos
};

inline double lin3(const double* k, double s, double c) { return k[0] * s + k[1] * c + k[2]; }

inline JointView view(const ArmAngleParametrisation& p, int j) {
  const JointFunction& f = p.joint[static_cast<std::size_t>(j)];
  return {f.kind, f.num.data(), f.den.data(), f.arg.data(), static_cast<double>(f.sign)};
}

inline JointView view(const FastParam& p, int j) {
  if (j % 2 == 0) {
    const std::size_t t = static_cast<std::size_t>(j / 2);
    return {JointFunctionKind::kTan, p.num[t].data(), p.den[t].data(), nullptr, 0.0};
  }
  if (j != 3) {
    const std::size_t k = static_cast<std::size_t>(j / 4);
    return {JointFunctionKind::kCos, nullptr, nullptr, p.arg[k].data(), p.sign[k]};
  }
  return {JointFunctionKind::kConstant, nullptr, nullptr, nullptr, 0.0};
}

// The limit checks of the arm-angle dependent joints with limits shrunk by margin_rad and the
// arm angles at which any of them meets its (shrunk) limit. False when some joint's shrunk range
// is empty (then no arm angle is feasible).
template <class P>
bool limit_roots(const Config& config, const P& param, double margin_rad,
                 std::array<JointCheck, kMaxChecks>& checks, int& nchecks, Roots& roots,
                 unsigned joint_mask = 0x7fu) {
  nchecks = 0;
  roots.n = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (j == 3 || (joint_mask & (1u << j)) == 0) continue;
    const JointView f = view(param, j);
    const double lo = config.q_min_rad[j] + margin_rad;
    const double hi = config.q_max_rad[j] - margin_rad;
    if (!(lo <= hi)) return false;
    const std::uint8_t who = static_cast<std::uint8_t>(1u << nchecks);
    JointCheck& t = checks[static_cast<std::size_t>(nchecks)];
    if (f.kind == JointFunctionKind::kTan) {
      if (hi - lo >= kTwoPi) continue;  // no constraint
      t.tan = true;
      t.num = {f.num[0], f.num[1], f.num[2]};
      t.den = {f.den[0], f.den[1], f.den[2]};
      fast_sincos(hi, t.shi, t.chi);
      if (lo == -hi) {  // symmetric limits (the R800's): one sincos
        t.clo = t.chi;
        t.slo = -t.shi;
      } else {
        fast_sincos(lo, t.slo, t.clo);
      }
      t.wide = hi - lo > kPi;
      ++nchecks;
      // q = lambda (or lambda + pi)  <=>  num cos(lambda) - den sin(lambda) = 0.
      std::array<double, 3> e_lo, e_hi;
      for (std::size_t i = 0; i < 3; ++i) {
        e_lo[i] = f.num[i] * t.clo - f.den[i] * t.slo;
        e_hi[i] = f.num[i] * t.chi - f.den[i] * t.shi;
      }
      roots.add_equation(e_lo[0], e_lo[1], e_lo[2], who, &t, t.clo, t.slo);
      roots.add_equation(e_hi[0], e_hi[1], e_hi[2], who, &t, t.chi, t.shi);
    } else if (f.kind == JointFunctionKind::kCos) {
      // q = sign * acos(f) in [lo, hi]  <=>  acos(f) in [tlo, thi]  <=>  f in [cos thi, cos tlo].
      const double tlo = f.sign > 0 ? std::max(lo, 0.0) : std::max(-hi, 0.0);
      const double thi = f.sign > 0 ? std::min(hi, kPi) : std::min(-lo, kPi);
      if (tlo > thi) return false;
      t.tan = false;
      t.num = {f.arg[0], f.arg[1], f.arg[2]};
      t.fmin = thi >= kPi ? -std::numeric_limits<double>::infinity() : fast_cos(thi);
      t.fmax = tlo <= 0.0 ? std::numeric_limits<double>::infinity() : fast_cos(tlo);
      ++nchecks;
      if (finite(t.fmin)) roots.add_equation(f.arg[0], f.arg[1], f.arg[2] - t.fmin, who, nullptr, 0, 0);
      if (finite(t.fmax)) roots.add_equation(f.arg[0], f.arg[1], f.arg[2] - t.fmax, who, nullptr, 0, 0);
    }
  }
  return true;
}

// Local model of the limit distance of the arm-angle dependent joints (all but joint 4) at one
// arm angle: per joint the distance to its nearer limit with its first and second derivatives in
// psi (closed form from the tan / cos structure of the joints), and their minimum f.
struct DistanceModel {
  std::array<double, 6> d, g, h;
  double f = 0.0;
  Joints q;                          // the joints at that arm angle
  Status status = Status::kOk;       // kSingular when q2 or q6 is at 0 (as joints_at_arm_angle)
};

constexpr std::array<int, 6> kPsiJoints = {0, 1, 2, 4, 5, 6};

// Value, first and second derivative in psi of a tan-type joint atan2(n, d) with n, d affine in
// (sin psi, cos psi); also n^2 + d^2.
inline void tan_joint_model(const double* kn, const double* kd, double s, double c, double& n,
                            double& d, double& qp, double& qpp, double& nd2) {
  n = kn[0] * s + kn[1] * c + kn[2];
  d = kd[0] * s + kd[1] * c + kd[2];
  const double n1 = kn[0] * c - kn[1] * s, d1 = kd[0] * c - kd[1] * s;
  const double n2 = kn[2] - n, d2 = kd[2] - d;
  nd2 = n * n + d * d;
  const double num = n1 * d - n * d1;          // q' = num / nd2
  const double num1 = n2 * d - n * d2;         // num'
  const double den1 = 2.0 * (n * n1 + d * d1);  // nd2'
  qp = num / nd2;
  qpp = (num1 * nd2 - num * den1) / (nd2 * nd2);
}

// The same for a cos-type joint sg * acos(f), f affine in (sin psi, cos psi), |sin q| = sq.
inline void cos_joint_model(const double* ka, double sg, double sq, double s, double c, double& f,
                            double& qp, double& qpp) {
  f = ka[0] * s + ka[1] * c + ka[2];
  const double f1 = ka[0] * c - ka[1] * s, f2 = ka[2] - f;
  qp = -sg * f1 / sq;
  qpp = -sg * (f2 * sq * sq + f * f1 * f1) / (sq * sq * sq);
}

template <class P>
void distance_model(const Config& cfg, const P& par, double psi, DistanceModel& m,
                    const Joints* known = nullptr) {
  double s, c;
  fast_sincos(psi, s, c);
  const JointView v1 = view(par, 0), v2 = view(par, 1), v3 = view(par, 2), v5 = view(par, 4),
                  v6 = view(par, 5), v7 = view(par, 6);
  std::array<double, 7> qp, qpp;
  double n1, d1, s2sq, n3, d3, dummy, n5, d5, s6sq, n7, d7, f2, f6;
  tan_joint_model(v1.num, v1.den, s, c, n1, d1, qp[0], qpp[0], s2sq);
  tan_joint_model(v3.num, v3.den, s, c, n3, d3, qp[2], qpp[2], dummy);
  tan_joint_model(v5.num, v5.den, s, c, n5, d5, qp[4], qpp[4], s6sq);
  tan_joint_model(v7.num, v7.den, s, c, n7, d7, qp[6], qpp[6], dummy);
  const double abs_s2 = std::sqrt(s2sq), abs_s6 = std::sqrt(s6sq);  // as joints_at
  cos_joint_model(v2.arg, v2.sign, abs_s2, s, c, f2, qp[1], qpp[1]);
  cos_joint_model(v6.arg, v6.sign, abs_s6, s, c, f6, qp[5], qpp[5]);
  Joints& q = m.q;
  if (known) {
    q = *known;
  } else {
    q[0] = fast_atan2(n1, d1);
    q[1] = fast_atan2(v2.sign * abs_s2, f2);
    q[2] = fast_atan2(n3, d3);
    q[3] = elbow(par);
    q[4] = fast_atan2(n5, d5);
    q[5] = fast_atan2(v6.sign * abs_s6, f6);
    q[6] = fast_atan2(n7, d7);
  }
  m.status = (abs_s2 < kSingularSinTolerance || abs_s6 < kSingularSinTolerance) ? Status::kSingular
                                                                                : Status::kOk;
  m.f = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < kPsiJoints.size(); ++k) {
    const int j = kPsiJoints[k];
    const std::size_t uj = static_cast<std::size_t>(j);
    const double to_lo = q[j] - cfg.q_min_rad[j], to_hi = cfg.q_max_rad[j] - q[j];
    double gp = qp[uj], hp = qpp[uj];
    if (!finite(gp) || !finite(hp)) gp = hp = 0.0;  // q2 or q6 at 0: no usable derivative
    if (to_lo <= to_hi) {
      m.d[k] = to_lo;
      m.g[k] = gp;
      m.h[k] = hp;
    } else {
      m.d[k] = to_hi;
      m.g[k] = -gp;
      m.h[k] = -hp;
    }
    m.f = std::min(m.f, m.d[k]);
  }
}

// Maximiser of min_k (d_k + g_k x + h_k x^2 / 2) over x in [lo, hi] (lo <= 0 <= hi): the maximum
// of a minimum of parabolas lies at an end, at a vertex of one, or where two cross.
double model_step(const DistanceModel& m, double lo, double hi, double& model_value) {
  const double r = std::max(-lo, hi);
  double upper = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < 6; ++k) {
    upper = std::min(upper, m.d[k] + std::abs(m.g[k]) * r + 0.5 * std::max(m.h[k], 0.0) * r * r);
  }
  std::array<std::size_t, 6> act{};
  int na = 0;
  for (std::size_t k = 0; k < 6; ++k) {
    if (m.d[k] - std::abs(m.g[k]) * r + 0.5 * std::min(m.h[k], 0.0) * r * r <= upper) {
      act[static_cast<std::size_t>(na++)] = k;
    }
  }
  auto value = [&](double x) {
    double v = std::numeric_limits<double>::infinity();
    for (int i = 0; i < na; ++i) {
      const std::size_t k = act[static_cast<std::size_t>(i)];
      v = std::min(v, m.d[k] + x * (m.g[k] + 0.5 * m.h[k] * x));
    }
    return v;
  };
  double best_x = 0.0, best_v = m.f;
  auto consider = [&](double x) {
    if (!(x >= lo && x <= hi)) return;
    const double v = value(x);
    if (v > best_v || (v == best_v && std::abs(x) < std::abs(best_x))) {
      best_v = v;
      best_x = x;
    }
  };
  consider(lo);
  consider(hi);
  for (int i = 0; i < na; ++i) {
    const std::size_t k = act[static_cast<std::size_t>(i)];
    if (m.h[k] < 0.0) consider(-m.g[k] / m.h[k]);
    for (int i2 = i + 1; i2 < na; ++i2) {
      const std::size_t k2 = act[static_cast<std::size_t>(i2)];
      // (d_k - d_k2) + (g_k - g_k2) x + (h_k - h_k2) x^2 / 2 = 0
      const double a2 = 0.5 * (m.h[k] - m.h[k2]), a1 = m.g[k] - m.g[k2], a0 = m.d[k] - m.d[k2];
      if (std::abs(a2) * r <= 1e-12 * std::abs(a1)) {
        if (a1 != 0.0) consider(-a0 / a1);
        continue;
      }
      const double disc = a1 * a1 - 4.0 * a2 * a0;
      if (disc < 0.0) continue;
      const double qq = -0.5 * (a1 + std::copysign(std::sqrt(disc), a1));
      consider(qq / a2);
      if (qq != 0.0) consider(a0 / qq);
    }
  }
  model_value = best_v;
  return best_x;
}

// The trust region's first radius in local_maximise_limit_distance, and the step below which it
// is converging (quadratically: the next step would be below rounding), taken with the joints alone.
constexpr double kFirstTrustRadius_rad = 0.1;
constexpr double kConvergingStep_rad = 1e-7;

// Local maximiser of the limit distance of the arm-angle dependent joints on the arc `arc` (the
// whole circle when `full`), climbing from `start` (on the arc): a trust-region iteration on the
// closed-form second-order model of every joint. Quadratic convergence at a smooth maximum and at
// a kink (two joints equally near their limits); a start at the maximiser costs two evaluations.
template <class P>
DistanceModel local_maximise_limit_distance(const Config& cfg, const P& par,
                                            const ArmAngleInterval& arc, bool full, double start,
                                            const Joints* q_start, double& psi_out) {
  const double base = full ? start : arc.lo_rad;
  const double width = arc.width_rad();
  double t = full ? 0.0 : offset_on_arc(arc, start);
  DistanceModel m;
  distance_model(cfg, par, base + t, m, q_start);
  double radius = kFirstTrustRadius_rad;
  for (int it = 0; it < 100; ++it) {
    const double lo = full ? -radius : std::max(-radius, -t);
    const double hi = full ? radius : std::min(radius, width - t);
    double predicted = 0.0;
    const double x = model_step(m, lo, hi, predicted);
    const double gain = predicted - m.f;
    if (!(gain > 0.0) || std::abs(x) < 1e-12) break;
    // Below this the distance values cannot tell better from worse (at a flat maximum a step of
    // 1e-7 rad gains 1e-16): there the model, from exact derivatives, decides, as long as the
    // value does not drop beyond rounding.
    constexpr double kNoise_rad = 1e-14;
    const bool model_decides = gain <= kNoise_rad;
    auto better = [&](double f_new) {
      return f_new > m.f || (model_decides && f_new >= m.f - kNoise_rad);
    };
    if (std::abs(x) < kConvergingStep_rad) {
      // Converging (quadratically): the step after this one would be of order x^2, below
      // rounding. Take it with the joints alone (no derivatives).
      double s, c;
      fast_sincos(base + t + x, s, c);
      Joints q;
      const Status st = joints_at(par, s, c, q);
      if (better(psi_joint_limit_distance(cfg, q))) {
        t += x;
        m.q = q;
        m.status = st;
      }
      break;
    }
    DistanceModel next;
    distance_model(cfg, par, base + t + x, next);
    const double actual = next.f - m.f;
    if (better(next.f)) {
      t += x;
      m = next;
      if (std::abs(x) < 1e-9) break;  // the next step is of order x^2
      if (actual > 0.75 * gain && std::abs(x) > 0.5 * radius) radius *= 2.0;
      if (!model_decides && actual < 0.25 * gain) radius = 0.5 * std::abs(x);
    } else {
      radius = 0.25 * std::abs(x);
      if (radius < 1e-12) break;
    }
  }
  psi_out = wrap_angle_rad(base + t);
  return m;
}

// The arc of arm angles around a seed at which every joint is within its limits, up to the nearest
// arm angle on either side at which some joint meets a limit: the seed's feasible arc, or a sub-arc
// of it when such a root only touches a limit. The roots of the interval computation without its
// sort and segment checks. False (use feasible_arm_angle_intervals) when a root is too close to
// the seed to tell its sides apart.
template <class P>
bool hard_arc_around(const Config& cfg, const P& par, double seed, double seed_s, double seed_c,
                     ArmAngleInterval& arc, bool& full) {
  // Nearest root each way, as the rotation (c, s) from the seed to it, by pseudo-angle
  // (Roots::pseudo_angle, 4 per turn).
  double best_ccw = 5.0, best_cw = 5.0;
  double ccw_c = 1.0, ccw_s = 0.0, cw_c = 1.0, cw_s = 0.0;
  bool near_seed = false;
  auto consider = [&](double rc0, double rs0) {
    const double rc = seed_c * rc0 + seed_s * rs0;
    const double rs = seed_c * rs0 - seed_s * rc0;
    const double key = Roots::pseudo_angle(rc, rs);  // [-2, 2)
    if (std::abs(key) < 1e-12) near_seed = true;
    const double ccw = key > 0.0 ? key : key + 4.0;
    const double cw = key < 0.0 ? -key : 4.0 - key;
    if (ccw < best_ccw) {
      best_ccw = ccw;
      ccw_c = rc;
      ccw_s = rs;
    }
    if (cw < best_cw) {
      best_cw = cw;
      cw_c = rc;
      cw_s = rs;
    }
  };
  // Roots of a sin + b cos + k = 0 (as Roots::add_equation); with a limit direction (cl, sl) of a
  // tan-type joint only those where the joint points along it.
  auto roots_of = [&](double a, double b, double k, const JointView* f, double cl, double sl) {
    const double r2 = a * a + b * b;
    if (!(r2 > 1e-28)) return;
    const double disc = r2 - k * k;
    if (disc < 0.0) return;
    const double sq = std::sqrt(disc);
    const double inv = 1.0 / r2;
    auto keep = [&](double cc, double ss) {
      return f == nullptr || lin3(f->num, ss, cc) * sl + lin3(f->den, ss, cc) * cl >= -1e-9;
    };
    const double c1 = (-k * b - sq * a) * inv, s1 = (-k * a + sq * b) * inv;
    if (keep(c1, s1)) consider(c1, s1);
    if (sq > 0.0) {
      const double c2 = (-k * b + sq * a) * inv, s2 = (-k * a - sq * b) * inv;
      if (keep(c2, s2)) consider(c2, s2);
    }
  };
  for (int j = 0; j < kNumJoints; ++j) {
    if (j == 3) continue;
    const JointView f = view(par, j);
    const double lo = cfg.q_min_rad[j], hi = cfg.q_max_rad[j];
    if (!(lo <= hi)) return false;
    if (f.kind == JointFunctionKind::kTan) {
      if (hi - lo >= kTwoPi) continue;
      double shi, chi, slo, clo;
      fast_sincos(hi, shi, chi);
      if (lo == -hi) {
        clo = chi;
        slo = -shi;
      } else {
        fast_sincos(lo, slo, clo);
      }
      for (int side = 0; side < 2; ++side) {
        const double cl = side == 0 ? clo : chi, sl = side == 0 ? slo : shi;
        roots_of(f.num[0] * cl - f.den[0] * sl, f.num[1] * cl - f.den[1] * sl,
                 f.num[2] * cl - f.den[2] * sl, &f, cl, sl);
      }
    } else if (f.kind == JointFunctionKind::kCos) {
      const double tlo = f.sign > 0 ? std::max(lo, 0.0) : std::max(-hi, 0.0);
      const double thi = f.sign > 0 ? std::min(hi, kPi) : std::min(-lo, kPi);
      if (tlo > thi) return false;
      if (thi < kPi) roots_of(f.arg[0], f.arg[1], f.arg[2] - fast_cos(thi), nullptr, 0.0, 0.0);
      if (tlo > 0.0) roots_of(f.arg[0], f.arg[1], f.arg[2] - fast_cos(tlo), nullptr, 0.0, 0.0);
    }
  }
  if (near_seed) return false;
  full = best_ccw > 4.0;  // no root at all
  if (full) {
    arc = {-kPi, kPi};
    return true;
  }
  double up = fast_atan2(ccw_s, ccw_c);  // arc lengths from the seed to the roots, in (0, 2 pi)
  if (up <= 0.0) up += kTwoPi;
  double down = fast_atan2(-cw_s, cw_c);
  if (down <= 0.0) down += kTwoPi;
  arc.lo_rad = wrap_angle_rad(seed - down);
  arc.hi_rad = arc.lo_rad + std::min(down + up, kTwoPi);
  return true;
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
    case Status::kDiscontinuous:
      return "discontinuous";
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
  return to_isometry(chain<7>(config, q_rad));
}

namespace detail {

JointTrig joint_trig(const Joints& q_rad) noexcept {
  JointTrig t;
  sincos_n<kNumJoints>(q_rad, t.s.data(), t.c.data());
  return t;
}

Eigen::Isometry3d forward_kinematics(const Config& config, const JointTrig& trig) noexcept {
  return to_isometry(chain_sc(config, trig.s.data(), trig.c.data(), std::make_integer_sequence<int, kNumJoints>{}));
}

}  // namespace detail

Eigen::Vector3d elbow_position_m(const Config& config, const Joints& q_rad) noexcept {
  const Frame f = chain<2>(config, q_rad);
  return to_eigen(f.p + config.d_se_m * f.z);
}

Eigen::Vector3d wrist_position_m(const Config& config, const Joints& q_rad) noexcept {
  const Frame f = chain<4>(config, q_rad);
  return to_eigen(f.p + config.d_ew_m * f.z);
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

namespace {

// Validation of a flange pose and the shoulder -> wrist geometry both parametrisations start from:
// status kOk, or why there is no parametrisation (l = |x_sw| as far as it is known, else 0).
struct WristGeometry {
  Status status = Status::kInvalidInput;
  double l = 0.0;
  double l2 = 0.0, rxy = 0.0;  // |x_sw|^2, distance of x_sw from the base z axis
  double c4 = 1.0, s4 = 0.0;   // the elbow's cosine and sine (sign gc4)
  V3 xsw{0.0, 0.0, 0.0};       // shoulder -> wrist centre
  const double* r07 = nullptr;  // the flange pose's 4x4 matrix, column-major
};

LAPROB_ALWAYS_INLINE void wrist_geometry(const Config& config, const Eigen::Isometry3d& flange_pose, GlobalConfig gc,
                                         WristGeometry& g) {
  g.status = Status::kInvalidInput;
  g.l = 0.0;
  // Isometry3d stores the 4x4 matrix column-major: columns x, y, z of R07, then the origin.
  const double* m = flange_pose.matrix().data();
  g.r07 = m;
  if (!gc_valid(gc)) return;
  // Finite translation (0 * v is 0 for every finite v and NaN otherwise); the rotation is finite
  // when it passes the orthonormality test below (which NaN and inf entries fail).
  if (0.0 * m[12] + 0.0 * m[13] + 0.0 * m[14] != 0.0) return;
  if (!(config.d_se_m > 0.0 && config.d_ew_m > 0.0 && finite(config.d_se_m + config.d_ew_m) &&
        finite(config.d_bs_m) && finite(config.d_wf_m))) {
    return;
  }
  {
    const V3 x7{m[0], m[1], m[2]}, y7{m[4], m[5], m[6]}, z7{m[8], m[9], m[10]};
    constexpr double kTol = 1e-6;
    if (!(std::abs(dot(x7, x7) - 1.0) <= kTol && std::abs(dot(y7, y7) - 1.0) <= kTol &&
          std::abs(dot(z7, z7) - 1.0) <= kTol && std::abs(dot(x7, y7)) <= kTol &&
          std::abs(dot(x7, z7)) <= kTol && std::abs(dot(y7, z7)) <= kTol &&
          dot(cross(x7, y7), z7) >= 0.0)) {
      return;
    }
  }
  const double dse = config.d_se_m;
  const double dew = config.d_ew_m;
  // The elbow angle is ill-conditioned near the stretched arm (dq4/d|x_sw| ~ 1 / (d_se d_ew sin q4)):
  // x_sw, |x_sw|^2 and cos q4 are computed with unfused products, so that they round the same in
  // every variant of the callers (detail/fast_math.hpp: LAPROB_KINEMATICS_HOT).
  using ::laprob::detail::unfused;
  const V3 xsw{m[12] - unfused(m[8] * config.d_wf_m), m[13] - unfused(m[9] * config.d_wf_m),
               m[14] - unfused(m[10] * config.d_wf_m) - config.d_bs_m};
  const double rxy2 = unfused(xsw.x * xsw.x) + unfused(xsw.y * xsw.y);
  const double l2 = rxy2 + unfused(xsw.z * xsw.z);
  // |x_sw| and its distance from the base z axis, in one square root instruction.
  const ::laprob::detail::V2d roots = ::laprob::detail::sqrt2(::laprob::detail::V2d{l2, rxy2});
  const double l = roots[0];
  g.l = l;
  if (l > dse + dew + kReachSlack_m) {
    g.status = Status::kOutOfReach;
    return;
  }
  if (l < kShoulderWristMin_m) {
    g.status = Status::kSingular;
    return;
  }
  if (l < std::abs(dse - dew) - kReachSlack_m) {
    g.status = Status::kOutOfReach;
    return;
  }
  const double rxy = roots[1];
  if (rxy < kAxisTolerance_m) {
    g.status = Status::kSingular;
    return;
  }
  // Elbow.
  const double c4 =
      std::clamp((l2 - unfused(dse * dse) - unfused(dew * dew)) / unfused(2.0 * dse * dew), -1.0, 1.0);
  g.s4 = gc.gc4 * std::sqrt(std::max(0.0, 1.0 - unfused(c4 * c4)));
  g.c4 = c4;
  g.l2 = l2;
  g.rxy = rxy;
  g.xsw = xsw;
  g.status = Status::kOk;
}

// The reference arm of the arm-angle parametrisation (see parametrise) into `fp` from the
// validated geometry: elbow, reference shoulder, As and Bs. The joint coefficient triples follow
// in complete_param.
LAPROB_ALWAYS_INLINE void build_reference_from(const Config& config, const WristGeometry& g, GlobalConfig gc,
                                               FastParam& fp, bool with_q4) {
  fp.status = Status::kInvalidInput;
  fp.gc = gc;
  fp.l = g.l;
  const double dse = config.d_se_m;
  const double dew = config.d_ew_m;
  const double l = g.l, rxy = g.rxy, c4 = g.c4, s4 = g.s4;
  const V3 xsw = g.xsw;
  // Reference arm (q3 = 0): q1o = azimuth of x_sw, q2o = polar angle of x_sw + elbow offset.
  const double c1 = xsw.x / rxy, s1 = xsw.y / rxy;
  const double ct = xsw.z / l, st = rxy / l;
  const double cb = (dse + dew * c4) / l, sb = dew * s4 / l;
  const double c2 = ct * cb - st * sb, s2 = st * cb + ct * sb;
  // Columns of R03o = [[c1 c2, c1 s2, s1], [s1 c2, s1 s2, -c1], [-s2, c2, 0]].
  const V3 r0{c1 * c2, s1 * c2, -s2}, r1{c1 * s2, s1 * s2, c2}, r2{s1, -c1, 0.0};
  const V3 u{xsw.x / l, xsw.y / l, xsw.z / l};
  fp.u = u;
  // As = [u]x R03o, Cs = u u^T R03o, Bs = R03o - Cs (= -[u]x^2 R03o), column by column.
  const double v0 = dot(u, r0), v1 = dot(u, r1), v2 = dot(u, r2);
  fp.v = {v0, v1, v2};
  {
    const V3 a0 = cross(u, r0), a1 = cross(u, r1), a2 = cross(u, r2);
    const V3 b0 = r0 - v0 * u, b1 = r1 - v1 * u, b2 = r2 - v2 * u;
    fp.as = {a0.x, a0.y, a0.z, a1.x, a1.y, a1.z, a2.x, a2.y, a2.z};
    fp.bs = {b0.x, b0.y, b0.z, b1.x, b1.y, b1.z, b2.x, b2.y, b2.z};
  }
  fp.sign = {static_cast<double>(gc.gc2), static_cast<double>(gc.gc6)};
  fp.c4 = c4;
  fp.s4 = s4;
  fp.r0 = r0;
  fp.r1 = r1;
  fp.r2 = r2;
  fp.r07 = g.r07;
  if (with_q4) fp.q4 = fast_atan2(s4, c4);  // else the caller's (paired with another atan2)
  fp.status = Status::kOk;
}

// The reference arm of the arm-angle parametrisation (see parametrise) into `fp`: validation,
// elbow, reference shoulder, As and Bs; fp.status says whether the parametrisation exists. The
// joint coefficient triples follow in complete_param.
void build_reference(const Config& config, const Eigen::Isometry3d& flange_pose, GlobalConfig gc,
                     FastParam& fp, bool with_q4 = true) {
  WristGeometry g;
  wrist_geometry(config, flange_pose, gc, g);
  if (g.status != Status::kOk) {
    fp.status = g.status;
    fp.gc = gc;
    fp.l = g.l;
    return;
  }
  build_reference_from(config, g, gc, fp, with_q4);
}

// The joint coefficient triples of a parametrisation from build_reference.
void complete_param(FastParam& fp) {
  const double* m = fp.r07;
  const double g2 = fp.sign[0], g6 = fp.sign[1];
  const double c4 = fp.c4, s4 = fp.s4;
  const V3 u = fp.u, r0 = fp.r0, r1 = fp.r1, r2 = fp.r2;
  const double v0 = fp.v[0], v1 = fp.v[1], v2 = fp.v[2];
  const auto& as = fp.as;
  const auto& bs = fp.bs;
  // R03 = [[c1c2c3 - s1s3, c1s2, c1c2s3 + s1c3], [s1c2c3 + c1s3, s1s2, s1c2s3 - c1c3],
  //        [-s2c3, c2, -s2s3]]
  fp.num[0] = {g2 * as[4], g2 * bs[4], g2 * (v1 * u.y)};
  fp.den[0] = {g2 * as[3], g2 * bs[3], g2 * (v1 * u.x)};
  fp.arg[0] = {as[5], bs[5], v1 * u.z};
  fp.num[1] = {-g2 * as[8], -g2 * bs[8], -g2 * (v2 * u.z)};
  fp.den[1] = {-g2 * as[2], -g2 * bs[2], -g2 * (v0 * u.z)};
  // R47 = R34^T R03^T R07: entry (i, j) = (X R34.col(i)) . R07.col(j) for X in {As, Bs, Cs};
  // R34 = [[c4, 0, -s4], [s4, 0, c4], [0, -1, 0]]. With W = R03o R34 (columns w0, w1, w2):
  // As entries (u x w_i) . r_j = w_i . (r_j x u), Cs entries (u . w_i)(u . r_j), Bs = W - Cs.
  // Only the entries the joints use: (0,2), (1,2), (2,2), (2,0), (2,1).
  // R47 = [[c5c6c7 - s5s7, -c5c6s7 - s5c7, c5s6], [s5c6c7 + c5s7, -s5c6s7 + c5c7, s5s6],
  //        [-s6c7, s6s7, c6]]
  const V3 x7{m[0], m[1], m[2]}, y7{m[4], m[5], m[6]}, z7{m[8], m[9], m[10]};
  const V3 w0 = c4 * r0 + s4 * r1;
  const V3 w2 = c4 * r1 - s4 * r0;
  const double uw0 = c4 * v0 + s4 * v1, uw2 = c4 * v1 - s4 * v0;  // u . w1 = -v2 (w1 = -r2)
  const double uz = dot(u, z7);
  {
    const V3 zu = cross(z7, u);
    // joint 5: (s5 s6, c5 s6) = (e12, e02)
    const double a02 = dot(w0, zu), a12 = -dot(r2, zu);
    const double c02 = uw0 * uz, c12 = -v2 * uz;
    fp.num[2] = {g6 * a12, g6 * (-dot(r2, z7) - c12), g6 * c12};
    fp.den[2] = {g6 * a02, g6 * (dot(w0, z7) - c02), g6 * c02};
  }
  {
    const V3 m2 = cross(u, w2);
    const double ux = dot(u, x7), uy = dot(u, y7);
    const double c22 = uw2 * uz, c20 = uw2 * ux, c21 = uw2 * uy;
    // joint 6: c6 = e22; joint 7: (s6 s7, -s6 c7) = (e21, e20)
    fp.arg[1] = {dot(m2, z7), dot(w2, z7) - c22, c22};
    fp.num[3] = {g6 * dot(m2, y7), g6 * (dot(w2, y7) - c21), g6 * c21};
    fp.den[3] = {-g6 * dot(m2, x7), -g6 * (dot(w2, x7) - c20), -g6 * c20};
  }
}

void build_param(const Config& config, const Eigen::Isometry3d& flange_pose, GlobalConfig gc,
                 FastParam& fp) {
  build_reference(config, flange_pose, gc, fp);
  if (fp.status == Status::kOk) complete_param(fp);
}

// The arguments (y, x) of the atan2 of each joint (joint 4: its sine and cosine).
struct JointArgs {
  std::array<double, kNumJoints> y, x;
};

// The sines and cosines of joints q_i = atan2(y_i, x_i): (y_i, x_i) / |(y_i, x_i)| (joint 4: its
// sine and cosine as they are). |(y_1, x_1)| = |sin q2| and |(y_5, x_5)| = |sin q6| are given; all
// of them are nonzero away from the singular configurations (kSingular).
LAPROB_ALWAYS_INLINE void trig_of_args(const JointArgs& a, double abs_s2, double abs_s6, detail::JointTrig& t) {
  using ::laprob::detail::V2d;
  // |(y_i, x_i)| for joints 2, 3 and 6, 7 (two per square root instruction), then the six
  // reciprocals, two per division.
  const V2d r23 = ::laprob::detail::sqrt2(V2d{a.y[1] * a.y[1] + a.x[1] * a.x[1], a.y[2] * a.y[2] + a.x[2] * a.x[2]});
  const V2d r67 = ::laprob::detail::sqrt2(V2d{a.y[5] * a.y[5] + a.x[5] * a.x[5], a.y[6] * a.y[6] + a.x[6] * a.x[6]});
  const V2d one{1.0, 1.0};
  const V2d i12 = one / V2d{abs_s2, r23[0]}, i35 = one / V2d{r23[1], abs_s6}, i67 = one / r67;
  const std::array<double, kNumJoints> inv = {i12[0], i12[1], i35[0], 1.0, i35[1], i67[0], i67[1]};
  for (std::size_t i = 0; i < 7; ++i) {
    t.s[i] = a.y[i] * inv[i];
    t.c[i] = a.x[i] * inv[i];
  }
  t.s[3] = a.y[3];  // the elbow's sine and cosine as they are
  t.c[3] = a.x[3];
}

// trig_of_args with the norms |(y_i, x_i)| given: (|sin q2|, |sin q6|) for joints 1, 5, then
// joints 2, 6 and 3, 7.
LAPROB_ALWAYS_INLINE void trig_of_norms(const JointArgs& a, ::laprob::detail::V2d r15, ::laprob::detail::V2d r26,
                                        ::laprob::detail::V2d r37, detail::JointTrig& t) {
  using ::laprob::detail::V2d;
  const V2d one{1.0, 1.0};
  const V2d i15 = one / r15, i26 = one / r26, i37 = one / r37;
  const std::array<double, kNumJoints> inv = {i15[0], i26[0], i37[0], 1.0, i15[1], i26[1], i37[1]};
  for (std::size_t i = 0; i < 7; ++i) {
    t.s[i] = a.y[i] * inv[i];
    t.c[i] = a.x[i] * inv[i];
  }
  t.s[3] = a.y[3];  // the elbow's sine and cosine as they are
  t.c[3] = a.x[3];
}

// The joints at the arm angle with sine s and cosine c straight from the reference (as
// joints_at, without the coefficient triples): R03 = As s + Bs c + u v^T column by column, then
// the entries of R47 = R34^T R03^T R07 the wrist joints use. With `args`, also the atan2
// arguments of each joint and |sin q2|, |sin q6|.
Status joints_at_direct(const FastParam& fp, double s, double c, Joints& q, JointArgs* args = nullptr,
                        double* abs_s2_out = nullptr, double* abs_s6_out = nullptr) {
  const auto& as = fp.as;
  const auto& bs = fp.bs;
  const V3 u = fp.u;
  auto col = [&](std::size_t k) {
    const double v = fp.v[k];
    return V3{as[3 * k] * s + bs[3 * k] * c + v * u.x, as[3 * k + 1] * s + bs[3 * k + 1] * c + v * u.y,
              as[3 * k + 2] * s + bs[3 * k + 2] * c + v * u.z};
  };
  const V3 k0 = col(0), k1 = col(1), k2 = col(2);
  const double g2 = fp.sign[0], g6 = fp.sign[1];
  const double n1 = g2 * k1.y, d1 = g2 * k1.x;
  const double abs_s2 = std::sqrt(n1 * n1 + d1 * d1);
  const double* m = fp.r07;
  const V3 x7{m[0], m[1], m[2]}, y7{m[4], m[5], m[6]}, z7{m[8], m[9], m[10]};
  const V3 w0 = fp.c4 * k0 + fp.s4 * k1;  // columns of R04 = R03 R34 (w1 = -k2)
  const V3 w2 = fp.c4 * k1 - fp.s4 * k0;
  const double n5 = -g6 * dot(k2, z7), d5 = g6 * dot(w0, z7);
  const double abs_s6 = std::sqrt(n5 * n5 + d5 * d5);
  const std::array<double, kNumJoints> y = {n1, g2 * abs_s2, -g2 * k2.z, fp.s4, n5, g6 * abs_s6, g6 * dot(w2, y7)};
  const std::array<double, kNumJoints> x = {d1, k1.z, -g2 * k0.z, fp.c4, d5, dot(w2, z7), -g6 * dot(w2, x7)};
  fast_atan2_2(y[0], x[0], y[1], x[1], q[0], q[1]);
  fast_atan2_2(y[2], x[2], y[4], x[4], q[2], q[4]);
  fast_atan2_2(y[5], x[5], y[6], x[6], q[5], q[6]);
  q[3] = fp.q4;
  if (args) {
    args->y = y;
    args->x = x;
    *abs_s2_out = abs_s2;
    *abs_s6_out = abs_s6;
  }
  return (abs_s2 < kSingularSinTolerance || abs_s6 < kSingularSinTolerance) ? Status::kSingular
                                                                            : Status::kOk;
}

inline Eigen::Vector3d to_vec(const std::array<double, 3>& k) { return Eigen::Vector3d(k[0], k[1], k[2]); }

// The public parametrisation of a FastParam.
void expand(const FastParam& fp, ArmAngleParametrisation& par) {
  par.status = fp.status;
  par.gc = fp.gc;
  par.shoulder_wrist_m = fp.l;
  if (fp.status != Status::kOk) return;
  auto& J = par.joint;
  for (int t = 0; t < 4; ++t) {
    JointFunction& f = J[static_cast<std::size_t>(2 * t)];
    f.kind = JointFunctionKind::kTan;
    f.num = to_vec(fp.num[static_cast<std::size_t>(t)]);
    f.den = to_vec(fp.den[static_cast<std::size_t>(t)]);
  }
  for (int k = 0; k < 2; ++k) {
    JointFunction& f = J[static_cast<std::size_t>(4 * k + 1)];
    f.kind = JointFunctionKind::kCos;
    f.arg = to_vec(fp.arg[static_cast<std::size_t>(k)]);
    f.sign = k == 0 ? fp.gc.gc2 : fp.gc.gc6;
  }
  J[3].kind = JointFunctionKind::kConstant;
  J[3].constant_rad = fp.q4;
  std::copy(fp.as.begin(), fp.as.end(), par.shoulder_a.data());
  std::copy(fp.bs.begin(), fp.bs.end(), par.shoulder_b.data());
  double* c = par.shoulder_c.data();
  for (int k = 0; k < 3; ++k) {
    const double vk = fp.v[static_cast<std::size_t>(k)];
    c[3 * k] = vk * fp.u.x;
    c[3 * k + 1] = vk * fp.u.y;
    c[3 * k + 2] = vk * fp.u.z;
  }
  par.shoulder_wrist_unit = to_eigen(fp.u);
}

}  // namespace

ArmAngleParametrisation parametrise(const Config& config, const Eigen::Isometry3d& flange_pose,
                                    GlobalConfig gc) noexcept {
  FastParam fp;
  build_param(config, flange_pose, gc, fp);
  ArmAngleParametrisation par;
  expand(fp, par);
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
  double s, c;
  fast_sincos(psi_rad, s, c);
  out.status = joints_at(par, s, c, out.q_rad);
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
  double a = 0.0, b = 0.0;
  shoulder_projection(param, q_rad, a, b);
  return angle_of(b, a);
}

namespace {
template <class P>
std::optional<double> towards(const P& param, const Eigen::Vector3d& direction) {
  if (param.status != Status::kOk || !direction.allFinite()) return std::nullopt;
  const double n = direction.norm();
  if (!(n > 0.0)) return std::nullopt;
  // Upper-arm direction R03(psi) y = As_y sin + Bs_y cos + Cs_y; As_y, Bs_y span the elbow circle.
  const double* pa = shoulder_a_data(param) + 3;
  const double* pb = shoulder_b_data(param) + 3;
  const double a = (pa[0] * direction.x() + pa[1] * direction.y() + pa[2] * direction.z()) / n;
  const double b = (pb[0] * direction.x() + pb[1] * direction.y() + pb[2] * direction.z()) / n;
  if (std::hypot(a, b) < 1e-9) return std::nullopt;
  return angle_of(b, a);
}
}  // namespace

std::optional<double> arm_angle_towards_rad(const ArmAngleParametrisation& param,
                                            const Eigen::Vector3d& direction) noexcept {
  return towards(param, direction);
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

namespace {
// feasible_arm_angle_intervals for the joints in joint_mask (bit j: joint j + 1) only.
template <class P>
ArmAngleIntervals compute_intervals(const Config& config, const P& param, double margin_rad,
                                    unsigned joint_mask) {
  ArmAngleIntervals out;
  if (param.status != Status::kOk || !(margin_rad >= 0.0) || !finite(margin_rad)) return out;
  const double q4 = elbow(param);
  if (!(q4 >= config.q_min_rad[3] && q4 <= config.q_max_rad[3])) return out;

  std::array<JointCheck, kMaxChecks> checks;
  int nchecks = 0;
  Roots roots;
  if (!limit_roots(config, param, margin_rad, checks, nchecks, roots, joint_mask)) return out;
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
}  // namespace

ArmAngleIntervals feasible_arm_angle_intervals(const Config& config,
                                               const ArmAngleParametrisation& param,
                                               double margin_rad) noexcept {
  return compute_intervals(config, param, margin_rad, 0x7fu);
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

namespace {

// solve, once the seed (if any) is not kept as it is: the interval-based part of the policy. Sets
// psi and the joints j there, or a refusal in res.status. `seed_feasible`: the seed keeps every
// joint within its hard limits, with joints *seed_q (only evaluated when !wants_move).
void solve_off_seed(const Config& config, const FastParam& par, const SolveOptions& options,
                    const std::optional<double>& seed, double seed_s, double seed_c,
                    const std::optional<double>& pref, double max_step, bool wants_move,
                    bool seed_feasible, const Joints* seed_q, double& psi, ArmAngleJoints& j,
                    SolveResult& res) {
  const double margin = config.limit_margin_rad;
  j.status = Status::kInvalidInput;  // joints not evaluated at psi yet
  if (!seed) {
    const ArmAngleIntervals hard = compute_intervals(config, par, 0.0, 0x7fu);
    if (hard.empty()) {
      res.status = Status::kNoFeasibleArmAngle;
      return;
    }
    std::optional<double> pick;
    if (pref) pick = compute_intervals(config, par, margin, 0x7fu).nearest(*pref);
    if (!pick) pick = maximise_limit_distance(config, par, hard).psi;
    psi = *pick;
  } else {
    std::optional<ArmAngleIntervals> soft;  // margin arcs (all of them), once computed
    ArmAngleIntervals soft_in_arc;          // margin arcs on the hard arc of the seed
    ArmAngleInterval hard_arc{};
    bool have_hard_arc = false, hard_arc_full = false;
    double start = *seed;  // the seed, or the nearest feasible arm angle to it
    bool seed_in_margin = false;
    if (wants_move) {
      soft = compute_intervals(config, par, margin, 0x7fu);
      seed_in_margin = soft->contains(*seed);
    }
    if (seed_in_margin) {
      soft_in_arc = *soft;
    } else {
      if (seed_feasible && seed_q) {
        // The steady state near the limits: the seed is at (or within rounding of) the local
        // maximiser of the limit distance, and no arm angle meets the margin, as the joints limiting
        // it certify. The climb from the seed then takes one step below kConvergingStep_rad, too
        // short to reach a limit root (the seed is feasible and the step gains), so the seed's
        // feasible arc is not needed: climb on the whole circle and keep the result only when it
        // is such a step. Otherwise (a longer climb, or the margin attainable) the general path.
        double psi_max = 0.0;
        const DistanceModel m =
            local_maximise_limit_distance(config, par, ArmAngleInterval{}, true, *seed, seed_q, psi_max);
        if (std::abs(wrap_angle_rad(psi_max - *seed)) < kConvergingStep_rad) {
          unsigned active = 0;  // bit j: joint j + 1
          for (std::size_t k = 0; k < kPsiJoints.size(); ++k) {
            if (m.d[k] <= m.f + 1e-6) active |= 1u << kPsiJoints[k];
          }
          if (compute_intervals(config, par, margin, active).empty()) {
            psi = psi_max;
            j.status = m.status;
            j.q_rad = m.q;
            return;
          }
        }
      }
      if (seed_feasible &&
          hard_arc_around(config, par, *seed, seed_s, seed_c, hard_arc, hard_arc_full)) {
        // The seed is on a feasible arc (bounded by the limit roots nearest to it, without the
        // interval computation) but short of the margin. If no arm angle at all meets the
        // margin, the policy is the local maximiser of the limit distance from the seed: climb
        // there, then certify that the margin is unattainable from the joints limiting the
        // maximum alone (the arm angles keeping those in their margin are a superset of the
        // margin set), and only when that fails from all joints.
        double psi_max = 0.0;
        const DistanceModel m =
            local_maximise_limit_distance(config, par, hard_arc, hard_arc_full, *seed, seed_q, psi_max);
        unsigned active = 0;  // bit j: joint j + 1
        for (std::size_t k = 0; k < kPsiJoints.size(); ++k) {
          if (m.d[k] <= m.f + 1e-6) active |= 1u << kPsiJoints[k];
        }
        bool unattainable = compute_intervals(config, par, margin, active).empty();
        if (!unattainable) {
          soft = compute_intervals(config, par, margin, 0x7fu);
          unattainable = soft->empty();
        }
        if (unattainable) {
          psi = psi_max;
          j.status = m.status;
          j.q_rad = m.q;
          return;
        }
      }
      const ArmAngleIntervals hard = compute_intervals(config, par, 0.0, 0x7fu);
      if (hard.empty()) {
        res.status = Status::kNoFeasibleArmAngle;
        return;
      }
      int arc = 0;
      nearest_point(hard, *seed, start, arc);
      // The seed's own arc has vanished and the nearest one is a jump away: another branch, with
      // no continuous path to it for this target. Refuse rather than command the jump.
      if (std::abs(wrap_angle_rad(start - *seed)) > options.max_arm_angle_jump_rad) {
        res.status = Status::kDiscontinuous;
        return;
      }
      hard_arc = hard.interval[static_cast<std::size_t>(arc)];
      hard_arc_full = hard_arc.width_rad() >= kTwoPi;
      have_hard_arc = true;
      if (!soft) soft = compute_intervals(config, par, margin, 0x7fu);
      for (int i = 0; i < soft->count; ++i) {
        const ArmAngleInterval& sv = soft->interval[static_cast<std::size_t>(i)];
        if (hard.full_circle || hard_arc.contains(sv.lo_rad + 0.5 * sv.width_rad())) {
          soft_in_arc.interval[static_cast<std::size_t>(soft_in_arc.count++)] = sv;
        }
      }
      soft_in_arc.full_circle = soft->full_circle;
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
      // Margin unattainable on the seed's arc: climb to the local maximiser of the limit distance
      // from the seed (a seed at last cycle's maximiser stays on it; no global search, which could
      // jump to another maximum of the arc).
      const DistanceModel m =
          local_maximise_limit_distance(config, par, hard_arc, hard_arc_full, start, nullptr, psi);
      j.status = m.status;
      j.q_rad = m.q;
    } else {
      psi = *seed;  // the seed met the margin but no margin arc was found: rounding; keep it
    }
  }
  if (j.status == Status::kInvalidInput) {
    double s, c;
    fast_sincos(psi, s, c);
    j.status = joints_at(par, s, c, j.q_rad);
  }
}

}  // namespace

namespace {

// The steady state of solve, seeded by previous joints without a preference: the seed (the
// closest arm angle of the previous joints) and the joints there, straight from the wrist
// geometry. The reference shoulder R03o of build_reference_from has, in the basis
// e_rho = (c1, s1, 0), e_phi = (-s1, c1, 0), e_z of the shoulder -> wrist azimuth, the columns
// r0 = c2 e_rho - s2 e_z, r1 = s2 e_rho + c2 e_z, r2 = -e_phi, with q2o = theta + beta
// (u = st e_rho + ct e_z at polar angle theta, beta the elbow offset: cb = (d_se + d_ew c4) / l,
// sb = d_ew s4 / l). Then u . R03o = (-sb, cb, 0), As = [u]x R03o = (cb e_phi, sb e_phi, n) and
// Bs = R03o - u u^T R03o = (cb n, sb n, -e_phi) with n = ct e_rho - st e_z, so that
// R03(psi) = As sin + Bs cos + Cs has the columns k0 = cb m - sb u, k1 = sb m + cb u,
// k2 = sin n - cos e_phi, m = sin e_phi + cos n; and R04 = R03 R34 the columns
// w0 = ca m + sa u, w1 = -k2, w2 = -sa m + ca u (ca = c4 cb + s4 sb, sa = s4 cb - c4 sb).
struct SeededEvaluation {
  double seed = 0.0, seed_s = 0.0, seed_c = 1.0;  // the seed arm angle, its sine and cosine
  double q4 = 0.0;                                // the elbow
  Status joints_status = Status::kInvalidInput;   // joints_at_direct's status of q
  Joints q;                                       // the joints at the seed
};

// The sines and cosines of joints 1..3 of the previous joints (evaluate_seeded's first step, independent
// of the target: computed first, so that it overlaps the target's own chain of roots and divisions).
struct PreviousShoulderTrig {
  double s1, c1, s2, c2, s3, c3;
};

LAPROB_ALWAYS_INLINE PreviousShoulderTrig previous_shoulder_trig(const Joints& previous) {
  PreviousShoulderTrig t;
  double spare_s, spare_c;
  fast_sincos_2(previous[0], previous[1], t.s1, t.c1, t.s2, t.c2);
  fast_sincos_2(previous[2], previous[2], t.s3, t.c3, spare_s, spare_c);  // branch-free; a spare lane
  return t;
}

// With `trig`, also the sines and cosines of the joints at the seed ((y_i, x_i) / |(y_i, x_i)| of
// their atan2 arguments, as trig_of_args), computed before the joints' own atan2: the forward
// kinematics that follows waits for them, not for the joints.
LAPROB_ALWAYS_INLINE void evaluate_seeded(const Config& config, const WristGeometry& g, GlobalConfig gc,
                                          const PreviousShoulderTrig& pt, SeededEvaluation& e,
                                          detail::JointTrig* trig) {
  using ::laprob::detail::V2d;
  const double dse = config.d_se_m, dew = config.d_ew_m;
  const V2d inv = V2d{1.0, 1.0} / V2d{g.l, g.rxy};
  const double inv_l = inv[0], inv_rxy = inv[1];
  const double c1 = g.xsw.x * inv_rxy, s1 = g.xsw.y * inv_rxy;
  const double ct = g.xsw.z * inv_l, st = g.rxy * inv_l;
  const double c4 = g.c4, s4 = g.s4;
  const double cb = (dse + dew * c4) * inv_l, sb = dew * s4 * inv_l;
  const double ca = c4 * cb + s4 * sb, sa = s4 * cb - c4 * sb;
  const V3 u = inv_l * g.xsw;
  const V3 ephi{-s1, c1, 0.0};
  const V3 n{ct * c1, ct * s1, -st};
  // The previous shoulder R03(q) = [[c1c2c3 - s1s3, c1s2, c1c2s3 + s1c3],
  // [s1c2c3 + c1s3, s1s2, s1c2s3 - c1c3], [-s2c3, c2, -s2s3]] (columns p0, p1, p2), and its
  // Frobenius projection onto the circle: a = <As, R03(q)>, b = <Bs, R03(q)>.
  const double pc1 = pt.c1, ps1 = pt.s1, pc2 = pt.c2, ps2 = pt.s2, pc3 = pt.c3, ps3 = pt.s3;
  const double pc1c2 = pc1 * pc2, ps1c2 = ps1 * pc2;
  const V3 p0{pc1c2 * pc3 - ps1 * ps3, ps1c2 * pc3 + pc1 * ps3, -ps2 * pc3};
  const V3 p1{pc1 * ps2, ps1 * ps2, pc2};
  const V3 p2{pc1c2 * ps3 + ps1 * pc3, ps1c2 * ps3 - pc1 * pc3, -ps2 * ps3};
  const double a = cb * dot(ephi, p0) + sb * dot(ephi, p1) + dot(n, p2);
  const double b = cb * dot(n, p0) + sb * dot(n, p1) - dot(ephi, p2);
  const double r = std::sqrt(a * a + b * b);
  const bool r_normal = r > 1e-150 && r < 1e150;
  if (r_normal) {
    const double inv_r = 1.0 / r;
    e.seed_s = a * inv_r;
    e.seed_c = b * inv_r;
  } else {
    fast_sincos(angle_of(b, a), e.seed_s, e.seed_c);
  }
  // The joints at the seed (as joints_at_direct).
  const double s = e.seed_s, c = e.seed_c;
  const V3 m = s * ephi + c * n;
  const V3 k0 = cb * m - sb * u, k1 = sb * m + cb * u, k2 = s * n - c * ephi;
  const double* r07 = g.r07;
  const V3 x7{r07[0], r07[1], r07[2]}, y7{r07[4], r07[5], r07[6]}, z7{r07[8], r07[9], r07[10]};
  const double g2 = gc.gc2, g6 = gc.gc6;
  const double n1 = g2 * k1.y, d1 = g2 * k1.x;
  const double mz = dot(m, z7), uz = dot(u, z7);
  const double n5 = -g6 * dot(k2, z7), d5 = g6 * (ca * mz + sa * uz);
  const double w2z = ca * uz - sa * mz;
  const double w2y = ca * dot(u, y7) - sa * dot(m, y7), w2x = ca * dot(u, x7) - sa * dot(m, x7);
  // |(y_i, x_i)| of every joint's atan2 at once (all from the entries, so that no root waits for
  // another): |sin q2| and |sin q6| (joints 1 and 5), then joints 2, 6 and 3, 7.
  const double s2sq = n1 * n1 + d1 * d1, s6sq = n5 * n5 + d5 * d5;
  const V2d abs_s = ::laprob::detail::sqrt2(V2d{s2sq, s6sq});
  const V2d r26 = ::laprob::detail::sqrt2(V2d{s2sq + k1.z * k1.z, s6sq + w2z * w2z});
  const V2d r37 = ::laprob::detail::sqrt2(V2d{k2.z * k2.z + k0.z * k0.z, w2y * w2y + w2x * w2x});
  const double abs_s2 = abs_s[0], abs_s6 = abs_s[1];
  JointArgs ar;
  ar.y = {n1, g2 * abs_s2, -g2 * k2.z, s4, n5, g6 * abs_s6, g6 * w2y};
  ar.x = {d1, k1.z, -g2 * k0.z, c4, d5, w2z, -g6 * w2x};
  if (trig) trig_of_norms(ar, abs_s, r26, r37, *trig);
  // The elbow, the seed and the six other joints: four pairs of atan2.
  double seed = 0.0;
  fast_atan2_2(s4, c4, a, b, e.q4, seed);
  e.seed = seed >= kPi ? -kPi : seed;  // as angle_of
  Joints& q = e.q;
  fast_atan2_2(ar.y[0], ar.x[0], ar.y[1], ar.x[1], q[0], q[1]);
  fast_atan2_2(ar.y[2], ar.x[2], ar.y[4], ar.x[4], q[2], q[4]);
  fast_atan2_2(ar.y[5], ar.x[5], ar.y[6], ar.x[6], q[5], q[6]);
  q[3] = e.q4;
  e.joints_status = (abs_s2 < kSingularSinTolerance || abs_s6 < kSingularSinTolerance) ? Status::kSingular
                                                                                     : Status::kOk;
}

// solve; with `trig`, also the sines and cosines of the returned joints (only with kOk).
LAPROB_KINEMATICS_HOT SolveResult solve_impl(const Config& config, const Eigen::Isometry3d& flange_pose,
                                             const SolveOptions& options, detail::JointTrig* trig) noexcept {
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

  const bool steady = !options.preferred_elbow_direction && !options.preferred_arm_angle_rad &&
                      options.previous_joints_rad && options.previous_joints_rad->allFinite();
  PreviousShoulderTrig pt{};
  if (steady) pt = previous_shoulder_trig(*options.previous_joints_rad);
  WristGeometry g;
  wrist_geometry(config, flange_pose, gc, g);
  if (g.status != Status::kOk) {
    res.status = g.status;
    return res;
  }
  FastParam fp;
  const double max_step = std::max(0.0, options.max_arm_angle_step_rad);
  double psi = 0.0;
  ArmAngleJoints j;                 // the joints at psi once known (status kInvalidInput until then)
  std::optional<double> seed_used;  // the continuity seed, if any

  if (steady) {
    // Steady state: previous joints, no preference. The seed keeps every joint limit_margin_rad
    // inside its limits (the usual case): return the joints there without the feasible-interval
    // computation; else continue with the interval-based policy from the seed.
    SeededEvaluation e;
    evaluate_seeded(config, g, gc, pt, e, trig);
    if (!(e.q4 >= config.q_min_rad[3] && e.q4 <= config.q_max_rad[3])) {
      res.status = Status::kNoFeasibleArmAngle;
      return res;
    }
    const Joints& q = e.q;
    const double dist = psi_joint_limit_distance(config, q);
    if (e.joints_status == Status::kOk && dist >= margin) {
      // Every joint is within its limits (joint 4 was checked above), so no boundary rounding;
      // only the joint-space continuity check is left.
      const Joints& prev = *options.previous_joints_rad;
      double jump = 0.0;
      for (int i = 0; i < kNumJoints; ++i) jump = std::max(jump, std::abs(q[i] - prev[i]));
      if (jump > options.max_joint_jump_rad) {
        res.status = Status::kDiscontinuous;
        return res;
      }
      res.status = Status::kOk;
      std::copy_n(q.data(), kNumJoints, res.q_rad.data());  // (an element copy: inlined in every variant)
      res.arm_angle_rad = e.seed;
      res.min_limit_distance_rad = std::min(dist, std::min(q[3] - config.q_min_rad[3], config.q_max_rad[3] - q[3]));
      res.margin_met = res.min_limit_distance_rad >= margin;
      res.arm_angle_step_rad = 0.0;
      return res;  // with *trig from evaluate_seeded
    }
    build_reference_from(config, g, gc, fp, false);
    fp.q4 = e.q4;
    complete_param(fp);
    seed_used = e.seed;
    const bool seed_feasible = e.joints_status == Status::kOk && dist >= 0.0;
    solve_off_seed(config, fp, options, std::optional<double>(e.seed), e.seed_s, e.seed_c, std::nullopt, max_step,
                   false, seed_feasible, seed_feasible ? &q : nullptr, psi, j, res);
    if (res.status != Status::kInvalidInput) return res;  // refused
  } else {
    build_reference_from(config, g, gc, fp, false);
    // The elbow, and with previous joints the continuity seed (their closest arm angle): one pair
    // of atan2. The elbow's limit is checked before the previous joints' finiteness, as always.
    const bool prev_finite = options.previous_joints_rad && options.previous_joints_rad->allFinite();
    double a = 0.0, b = 0.0, seed_angle = 0.0;
    if (prev_finite) {
      shoulder_projection(fp, *options.previous_joints_rad, a, b);
      fast_atan2_2(fp.s4, fp.c4, a, b, fp.q4, seed_angle);
      if (seed_angle >= kPi) seed_angle = -kPi;  // as angle_of
    } else {
      fp.q4 = fast_atan2(fp.s4, fp.c4);
    }
    if (!(fp.q4 >= config.q_min_rad[3] && fp.q4 <= config.q_max_rad[3])) {
      res.status = Status::kNoFeasibleArmAngle;
      return res;
    }

    // Continuity seed, with its sine and cosine.
    std::optional<double> seed;
    double seed_s = 0.0, seed_c = 1.0;
    if (options.previous_joints_rad) {
      if (!prev_finite) return res;
      seed = seed_angle;
      const double r = std::sqrt(a * a + b * b);
      if (r > 1e-150 && r < 1e150) {
        seed_s = a / r;
        seed_c = b / r;
      } else {
        fast_sincos(*seed, seed_s, seed_c);
      }
    } else if (options.previous_arm_angle_rad) {
      if (!finite(*options.previous_arm_angle_rad)) return res;
      seed = wrap_angle_rad(*options.previous_arm_angle_rad);
      fast_sincos(*seed, seed_s, seed_c);
    }
    // Preference.
    std::optional<double> pref;
    if (options.preferred_elbow_direction) pref = towards(fp, *options.preferred_elbow_direction);
    if (!pref && options.preferred_arm_angle_rad && finite(*options.preferred_arm_angle_rad)) {
      pref = wrap_angle_rad(*options.preferred_arm_angle_rad);
    }
    const bool wants_move = seed && pref && max_step > 0.0 && wrap_angle_rad(*pref - *seed) != 0.0;

    bool seed_in_margin = false;
    bool seed_feasible = false;  // the seed keeps every joint within its hard limits
    if (seed && !wants_move) {
      JointArgs args;
      double abs_s2 = 0.0, abs_s6 = 0.0;
      const Status st = joints_at_direct(fp, seed_s, seed_c, j.q_rad, trig ? &args : nullptr, &abs_s2, &abs_s6);
      const double dist = psi_joint_limit_distance(config, j.q_rad);
      seed_feasible = st == Status::kOk && dist >= 0.0;
      seed_in_margin = st == Status::kOk && dist >= margin;
      if (seed_in_margin) {
        // The seed keeps the margin. Every joint is within its limits (joint 4 was checked
        // above), so no boundary rounding; only the joint-space continuity check is left.
        const Joints& q = j.q_rad;
        if (options.previous_joints_rad) {
          const Joints& prev = *options.previous_joints_rad;
          double jump = 0.0;
          for (int i = 0; i < kNumJoints; ++i) jump = std::max(jump, std::abs(q[i] - prev[i]));
          if (jump > options.max_joint_jump_rad) {
            res.status = Status::kDiscontinuous;
            return res;
          }
        }
        res.status = Status::kOk;
        res.q_rad = q;
        res.arm_angle_rad = *seed;
        res.min_limit_distance_rad =
            std::min(dist, std::min(q[3] - config.q_min_rad[3], config.q_max_rad[3] - q[3]));
        res.margin_met = res.min_limit_distance_rad >= margin;
        res.arm_angle_step_rad = 0.0;
        if (trig) trig_of_args(args, abs_s2, abs_s6, *trig);
        return res;
      }
    }
    complete_param(fp);
    seed_used = seed;
    const Joints seed_q = j.q_rad;
    solve_off_seed(config, fp, options, seed, seed_s, seed_c, pref, max_step, wants_move, seed_feasible,
                   seed_feasible ? &seed_q : nullptr, psi, j, res);
    if (res.status != Status::kInvalidInput) return res;  // refused
  }
  if (j.status != Status::kOk) {
    res.status = j.status;
    return res;
  }
  // One pass over the joints: boundary rounding (clamp joints a hair outside a limit onto it;
  // anything more is a refusal), the limit distance, and the step from the previous joints.
  const Joints* prev = options.previous_joints_rad ? &*options.previous_joints_rad : nullptr;
  double dist = std::numeric_limits<double>::infinity(), jump = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    double& qi = j.q_rad[i];
    const double lo = config.q_min_rad[i], hi = config.q_max_rad[i];
    if (qi < lo) {
      if (qi < lo - kLimitRoundingSlack_rad) {
        res.status = Status::kNoFeasibleArmAngle;
        return res;
      }
      qi = lo;
    } else if (qi > hi) {
      if (qi > hi + kLimitRoundingSlack_rad) {
        res.status = Status::kNoFeasibleArmAngle;
        return res;
      }
      qi = hi;
    }
    dist = std::min(dist, std::min(qi - lo, hi - qi));
    if (prev) jump = std::max(jump, std::abs(qi - (*prev)[i]));
  }
  // Continuity in joint space too (near q2 or q6 = 0, A1/A3 or A5/A7 can spin for a small move).
  if (jump > options.max_joint_jump_rad) {
    res.status = Status::kDiscontinuous;
    return res;
  }
  res.status = Status::kOk;
  res.q_rad = j.q_rad;
  res.arm_angle_rad = wrap_angle_rad(psi);
  res.min_limit_distance_rad = dist;
  res.margin_met = dist >= margin;
  res.arm_angle_step_rad = seed_used ? wrap_angle_rad(psi - *seed_used) : 0.0;
  if (trig) *trig = detail::joint_trig(res.q_rad);
  return res;
}

}  // namespace

SolveResult solve(const Config& config, const Eigen::Isometry3d& flange_pose,
                  const SolveOptions& options) noexcept {
  return solve_impl(config, flange_pose, options, nullptr);
}

SolveResult detail::solve(const Config& config, const Eigen::Isometry3d& flange_pose,
                          const SolveOptions& options, JointTrig& trig) noexcept {
  return solve_impl(config, flange_pose, options, &trig);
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
