// The per-cycle joint-position guard: refuse (a jump of the target stream) -> per joint a velocity
// + acceleration limited tracker with an exact discrete stopping distance -> braking before the
// position limits -> final position clamp.

#include "laprob/fri/command_guard.hpp"

#include <algorithm>
#include <cmath>

namespace laprob::fri {

namespace {

std::uint8_t bit(int i) { return static_cast<std::uint8_t>(1u << i); }

// Largest step (rad, this cycle) after which a joint braking by `delta_rad` = qdd_max * dt^2 of step
// per cycle comes to rest within `distance_rad`. Steps s, s - delta, s - 2 delta, ... (the last
// one <= delta, then 0: every velocity change within qdd_max * dt) cover k s - delta k (k - 1) / 2
// in k cycles, i.e. v dt / 2 + v^2 / (2 a) for s = v dt on the grid. The inverse is piecewise
// linear; it is exact and consistent: from s = stopping_step(d), stopping_step(d - s) >= s - delta,
// so a joint on this bound never needs more than qdd_max to stop, and lands exactly (the last step
// is the remaining distance itself).
double stopping_step(double distance_rad, double delta_rad) {
  if (!(distance_rad > 0.0)) {
    return 0.0;
  }
  const double x = distance_rad / delta_rad;  // in units of delta
  // Smallest k with k (k + 1) / 2 >= x (the number of cycles of the stop, this one included).
  double k = std::max(1.0, std::ceil((std::sqrt(1.0 + 8.0 * x) - 1.0) / 2.0));
  while (k * (k + 1.0) / 2.0 < x) {
    k += 1.0;
  }
  while (k > 1.0 && (k - 1.0) * k / 2.0 >= x) {
    k -= 1.0;
  }
  return (distance_rad + delta_rad * k * (k - 1.0) / 2.0) / k;
}

// Relative slack on the acceleration bound: the velocity state is a finite difference of rounded
// positions (about 1e-13 rad/s at 1 ms), so a target exactly on a limit must not count as beyond.
constexpr double kSlack = 1e-9;

// The joints the guard limits (GuardConfig::joint_count, within 1..7).
int active_joints(const GuardConfig& c) { return std::clamp(c.joint_count, 1, iiwa7::kNumJoints); }

}  // namespace

void CommandGuard::seed(const iiwa7::Joints& q_rad, GuardReport* report) noexcept {
  GuardReport local;
  GuardReport& r = report != nullptr ? *report : local;
  r = GuardReport{};
  r.seeded = true;
  const int n = active_joints(*config_);
  iiwa7::Joints q = iiwa7::Joints::Zero();
  q.head(n) = q_rad.head(n);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(q[i])) {
      // A non-finite start position cannot be commanded from; stay unseeded.
      r.refused_non_finite = true;
      seeded_ = false;
      ++counters_.seeds;
      return;
    }
    const double lo = config_->arm.q_min_rad[i];
    const double hi = config_->arm.q_max_rad[i];
    if (q[i] < lo || q[i] > hi) {
      q[i] = std::clamp(q[i], lo, hi);
      r.position_mask = static_cast<std::uint8_t>(r.position_mask | bit(i));
    }
  }
  q_last_rad_ = q;
  qd_last_rad_s_.setZero();
  target_last_rad_ = q;
  target_continuous_ = false;
  refused_in_row_ = 0;
  seeded_ = true;
  ++counters_.seeds;
}

iiwa7::Joints CommandGuard::step(const iiwa7::Joints* target_rad, double dt_s,
                                 GuardReport* report) noexcept {
  GuardReport local;
  GuardReport& r = report != nullptr ? *report : local;
  r = GuardReport{};
  ++counters_.commands;
  // A missing target is the caller's own hold, not a target refused: it ends a run of refusals.
  const auto count_refusal = [&] {
    refused_in_row_ = r.refused_missing ? 0 : refused_in_row_ + 1;
    target_continuous_ = false;
    r.refused_in_row = refused_in_row_;
    r.persistent = refused_in_row_ >= static_cast<std::uint32_t>(std::max(1, config_->max_refusals_in_row));
    ++counters_.refused;
    if (r.persistent) {
      ++counters_.persistent;
    }
  };
  if (!seeded_ || !(dt_s > 0.0) || !std::isfinite(dt_s)) {
    r.invalid_period = true;
    if (!seeded_) {
      ++counters_.refused;
      return iiwa7::Joints::Zero();
    }
    count_refusal();
    qd_last_rad_s_.setZero();
    return q_last_rad_;
  }

  const iiwa7::Config& arm = config_->arm;
  const iiwa7::Joints q_prev = q_last_rad_;
  const int n = active_joints(*config_);

  // 1. Refusals: no target, a non-finite joint, or a jump of the target stream -> hold (brake to
  // rest). A jump is far from the last command AND from the last accepted target: the guard's own
  // lag behind a continuous stream (which it created) is no reason to stop following it.
  bool accepted = false;
  if (target_rad == nullptr) {
    r.refused_missing = true;
  } else if (!target_rad->head(n).allFinite()) {
    r.refused_non_finite = true;
  } else {
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, iiwa7::kNumJoints, 1> from_command =
        (target_rad->head(n) - q_prev.head(n)).cwiseAbs();
    Eigen::Index joint = 0;
    const double jump_rad = std::min(from_command.maxCoeff(&joint),
                                     (target_rad->head(n) - target_last_rad_.head(n)).cwiseAbs().maxCoeff());
    r.jump_joint = static_cast<int>(joint);
    if (jump_rad > config_->refuse_distance_rad) {
      r.refused_distance = true;
      r.jump_rad = jump_rad;
    } else {
      r.jump_joint = -1;
      accepted = true;
    }
  }

  iiwa7::Joints q_out = q_prev;
  for (int i = 0; i < n; ++i) {
    const double a = config_->qdd_max_rad_s2[i];
    const double v_max = arm.qd_max_rad_s[i];
    const double dv = a * dt_s;               // largest velocity change per cycle
    const double delta_rad = dv * dt_s;        // ... as a change of step
    const double u = qd_last_rad_s_[i];
    const double lo_rad = arm.q_min_rad[i];
    const double hi_rad = arm.q_max_rad[i];

    // 2. The velocity this cycle would like: on a refusal, rest; else the target stream's velocity
    // (finite difference of accepted targets) plus the largest approach speed from which the joint
    // still comes to rest relative to the stream without overshoot.
    double w_des = 0.0;
    double t = q_prev[i];
    double lag_after_rad = 0.0;  // target - command after this cycle if w_des is taken
    if (accepted) {
      t = (*target_rad)[i];
      const double v_ref = target_continuous_ ? (t - target_last_rad_[i]) / dt_s : 0.0;
      // Where the joint stands relative to the stream: the lag behind the previous target (the
      // target itself when the stream has just (re)started).
      const double e_rad = target_continuous_ ? target_last_rad_[i] - q_prev[i] : t - q_prev[i];
      const double s_rad = std::copysign(stopping_step(std::abs(e_rad), delta_rad), e_rad);
      w_des = v_ref + s_rad / dt_s;
      lag_after_rad = e_rad - s_rad;
    }
    // 3. Velocity and acceleration: |w - u| <= qdd_max dt, |w| <= qd_max.
    const double slack = kSlack * dv;
    const double w_hi = std::min(u + dv, v_max);
    const double w_lo = std::min(std::max(u - dv, -v_max), w_hi);
    double w = w_des;
    bool limited = false;
    if (w > w_hi + slack || w < w_lo - slack) {
      w = std::clamp(w, w_lo, w_hi);
      limited = true;
    }
    // 4. Braking: the speed towards a position limit stays low enough to stop on it (the same exact
    // stopping distance; wins over the acceleration limit, which it only meets when a seed or a
    // configuration change put the joint above its braking curve).
    const double up = stopping_step(hi_rad - q_prev[i], delta_rad) / dt_s;
    const double down = stopping_step(q_prev[i] - lo_rad, delta_rad) / dt_s;
    if (w > up || w < -down) {
      w = std::clamp(w, -down, up);
      limited = true;
      r.braking_mask = static_cast<std::uint8_t>(r.braking_mask | bit(i));
    }
    // Unlimited: exactly on the stream (an in-limit target passes through bit for bit).
    double q = accepted && !limited ? t - lag_after_rad : q_prev[i] + w * dt_s;
    // 5. Never outside the limits, whatever the rounding.
    if (q < lo_rad || q > hi_rad) {
      q = std::clamp(q, lo_rad, hi_rad);
      r.position_mask = static_cast<std::uint8_t>(r.position_mask | bit(i));
    }
    q_out[i] = q;

    // What kept an accepted target from being reached this cycle.
    if (accepted) {
      if (t < lo_rad || t > hi_rad) {
        r.position_mask = static_cast<std::uint8_t>(r.position_mask | bit(i));
      }
      const double z_rad = std::clamp(t, lo_rad, hi_rad) - q_prev[i];
      if (q != std::clamp(t, lo_rad, hi_rad)) {
        const bool far = std::abs(z_rad) > v_max * dt_s;
        if (far) {
          r.velocity_mask = static_cast<std::uint8_t>(r.velocity_mask | bit(i));
        }
        const bool at_speed = std::abs(q - q_prev[i]) >= v_max * dt_s * (1.0 - kSlack);
        if ((r.braking_mask & bit(i)) == 0 && !(far && at_speed)) {
          r.acceleration_mask = static_cast<std::uint8_t>(r.acceleration_mask | bit(i));
        }
      }
    }
  }

  qd_last_rad_s_ = (q_out - q_prev) / dt_s;
  q_last_rad_ = q_out;
  if (accepted) {
    target_last_rad_.setZero();
    target_last_rad_.head(n) = target_rad->head(n);
    target_continuous_ = true;
    refused_in_row_ = 0;
  } else {
    count_refusal();
  }
  r.lag_rad = (target_last_rad_ - q_out).cwiseAbs().maxCoeff();
  counters_.max_lag_rad = std::max(counters_.max_lag_rad, r.lag_rad);

  if (r.limited()) {
    ++counters_.limited;
  }
  if (r.position_mask != 0) {
    ++counters_.position;
  }
  if (r.velocity_mask != 0) {
    ++counters_.velocity;
  }
  if (r.acceleration_mask != 0) {
    ++counters_.acceleration;
  }
  if (r.braking_mask != 0) {
    ++counters_.braking;
  }
  return q_out;
}

}  // namespace laprob::fri
