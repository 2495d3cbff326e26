// The per-cycle joint-position guard: refuse -> position + velocity (iiwa7::guard_step) ->
// acceleration -> braking -> final position clamp.

#include "laprob/fri/command_guard.hpp"

#include <algorithm>
#include <cmath>

namespace laprob::fri {

namespace {

std::uint8_t bit(int i) { return static_cast<std::uint8_t>(1u << i); }

// Largest speed from which the joint can still stop within `distance_rad` when it first moves one
// more cycle at that speed and then brakes at `a` (v dt + v^2 / (2 a) <= distance).
double braking_speed(double distance_rad, double a, double dt) {
  if (distance_rad <= 0.0) {
    return 0.0;
  }
  return -a * dt + std::sqrt(a * a * dt * dt + 2.0 * a * distance_rad);
}

}  // namespace

void CommandGuard::seed(const iiwa7::Joints& q_rad, GuardReport* report) noexcept {
  GuardReport local;
  GuardReport& r = report != nullptr ? *report : local;
  r = GuardReport{};
  r.seeded = true;
  iiwa7::Joints q = q_rad;
  for (int i = 0; i < iiwa7::kNumJoints; ++i) {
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
  seeded_ = true;
  ++counters_.seeds;
}

iiwa7::Joints CommandGuard::step(const iiwa7::Joints* target_rad, double dt_s,
                                 GuardReport* report) noexcept {
  GuardReport local;
  GuardReport& r = report != nullptr ? *report : local;
  r = GuardReport{};
  ++counters_.commands;
  if (!seeded_ || !(dt_s > 0.0) || !std::isfinite(dt_s)) {
    r.invalid_period = true;
    ++counters_.refused;
    if (!seeded_) {
      return iiwa7::Joints::Zero();
    }
    qd_last_rad_s_.setZero();
    return q_last_rad_;
  }

  const iiwa7::Config& arm = config_->arm;
  const iiwa7::Joints& q_prev = q_last_rad_;

  // 1. Refusals: no target, a non-finite joint, or a target too far away -> hold (brake).
  iiwa7::Joints target = q_prev;
  if (target_rad == nullptr) {
    r.refused_missing = true;
  } else if (!target_rad->allFinite()) {
    r.refused_non_finite = true;
  } else if (((*target_rad) - q_prev).cwiseAbs().maxCoeff() > config_->refuse_distance_rad) {
    r.refused_distance = true;
  } else {
    target = *target_rad;
  }

  // 2. Position and velocity limits.
  const iiwa7::StepGuardResult pv = iiwa7::guard_step(arm, q_prev, target, dt_s);
  r.position_mask = pv.position_limited_mask;
  r.velocity_mask = pv.velocity_limited_mask;

  iiwa7::Joints q_out = pv.q_rad;
  for (int i = 0; i < iiwa7::kNumJoints; ++i) {
    const double a = config_->qdd_max_rad_s2[i];
    const double v_prev = qd_last_rad_s_[i];
    double v = (pv.q_rad[i] - q_prev[i]) / dt_s;
    // 3. Acceleration: |v - v_prev| <= a dt. v and v_prev are both within +-qd_max, so is the result.
    const double v_lo = v_prev - a * dt_s;
    const double v_hi = v_prev + a * dt_s;
    if (v < v_lo || v > v_hi) {
      v = std::clamp(v, v_lo, v_hi);
      r.acceleration_mask = static_cast<std::uint8_t>(r.acceleration_mask | bit(i));
    }
    // 4. Braking: the speed towards a limit stays low enough to stop before it (wins over the
    // acceleration limit: the position limit is the harder one).
    const double up = braking_speed(arm.q_max_rad[i] - q_prev[i], a, dt_s);
    const double down = braking_speed(q_prev[i] - arm.q_min_rad[i], a, dt_s);
    if (v > up || v < -down) {
      v = std::clamp(v, -down, up);
      r.braking_mask = static_cast<std::uint8_t>(r.braking_mask | bit(i));
    }
    double q = q_prev[i] + v * dt_s;
    // 5. Never outside the limits, whatever the rounding.
    if (q < arm.q_min_rad[i] || q > arm.q_max_rad[i]) {
      q = std::clamp(q, arm.q_min_rad[i], arm.q_max_rad[i]);
      r.position_mask = static_cast<std::uint8_t>(r.position_mask | bit(i));
    }
    q_out[i] = q;
  }

  qd_last_rad_s_ = (q_out - q_prev) / dt_s;
  q_last_rad_ = q_out;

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
  if (r.refused()) {
    ++counters_.refused;
  }
  return q_out;
}

}  // namespace laprob::fri
