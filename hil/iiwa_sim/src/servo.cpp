// Joint servo: delay queue -> rate-limited linear interpolator -> critically damped 2nd order.

#include "laprob/iiwa_sim/servo.hpp"

#include <algorithm>
#include <cmath>

namespace laprob::iiwa_sim {

namespace {
constexpr double kTwoPi = 6.283185307179586;
constexpr double kRestSpeed = 1e-4;
}  // namespace

double ramp_lag_s(const ServoConfig& config, double command_period_s) noexcept {
  const double wn = kTwoPi * config.natural_frequency_hz;
  return config.transport_delay_s + command_period_s + 2.0 * config.damping_ratio / wn;
}

ServoPlant::ServoPlant(const ServoConfig& config, const iiwa7::Joints& q0_rad, std::int64_t start_ns)
    : config_(config),
      wn_(kTwoPi * config.natural_frequency_hz),
      step_ns_(std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(config.step_s * 1e9)))),
      t_ns_(start_ns),
      q_(q0_rad),
      r_(q0_rad),
      goal_(q0_rad) {}

bool ServoPlant::command(std::int64_t arrival_ns, const iiwa7::Joints& goal_rad,
                         double duration_s) noexcept {
  if (count_ == kQueue) {
    return false;
  }
  Pending& p = queue_[(head_ + count_) % kQueue];
  p.effective_ns = arrival_ns + static_cast<std::int64_t>(std::llround(config_.transport_delay_s * 1e9));
  p.goal = goal_rad;
  p.duration_s = duration_s;
  ++count_;
  return true;
}

void ServoPlant::brake(double decel_rad_s2) noexcept {
  braking_ = true;
  brake_decel_ = decel_rad_s2;
  count_ = 0;
}

void ServoPlant::freeze() noexcept {
  frozen_ = true;
  braking_ = false;
  count_ = 0;
  qd_.setZero();
  rv_.setZero();
  r_ = q_;
  goal_ = q_;
}

bool ServoPlant::at_rest() const noexcept {
  return !braking_ && qd_.cwiseAbs().maxCoeff() < kRestSpeed &&
         rv_.cwiseAbs().maxCoeff() < kRestSpeed;
}

void ServoPlant::start_segment(const Pending& p) noexcept {
  frozen_ = false;
  braking_ = false;
  goal_ = p.goal;
  const double duration = std::max(p.duration_s, 1e-6);
  for (int i = 0; i < iiwa7::kNumJoints; ++i) {
    segment_speed_[i] = std::min(std::abs(goal_[i] - r_[i]) / duration, config_.qd_max_rad_s[i]);
  }
}

void ServoPlant::substep(double h) noexcept {
  if (frozen_) {
    return;
  }
  if (braking_) {
    bool moving = false;
    for (int i = 0; i < iiwa7::kNumJoints; ++i) {
      const double dv = brake_decel_ * h;
      if (std::abs(rv_[i]) <= dv) {
        rv_[i] = 0.0;
      } else {
        rv_[i] -= std::copysign(dv, rv_[i]);
        moving = true;
      }
      r_[i] += rv_[i] * h;
      if (r_[i] < config_.q_min_rad[i] || r_[i] > config_.q_max_rad[i]) {
        r_[i] = std::clamp(r_[i], config_.q_min_rad[i], config_.q_max_rad[i]);
        rv_[i] = 0.0;
      }
    }
    if (!moving) {
      braking_ = false;
      goal_ = r_;
      segment_speed_.setZero();
    }
  } else {
    for (int i = 0; i < iiwa7::kNumJoints; ++i) {
      const double max_step = segment_speed_[i] * h;
      const double step = std::clamp(goal_[i] - r_[i], -max_step, max_step);
      r_[i] += step;
      rv_[i] = step / h;
    }
  }
  const double k = wn_ * wn_;
  const double c = 2.0 * config_.damping_ratio * wn_;
  for (int i = 0; i < iiwa7::kNumJoints; ++i) {
    const double qdd = k * (r_[i] - q_[i]) - c * qd_[i];
    qd_[i] += qdd * h;
    q_[i] += qd_[i] * h;
  }
}

void ServoPlant::advance_to(std::int64_t now_ns) noexcept {
  const double h = static_cast<double>(step_ns_) * 1e-9;
  while (t_ns_ + step_ns_ <= now_ns) {
    // A goal effective at t_e moves the reference from the step that starts at t_e on.
    while (count_ > 0 && queue_[head_].effective_ns <= t_ns_) {
      start_segment(queue_[head_]);
      head_ = (head_ + 1) % kQueue;
      --count_;
    }
    substep(h);
    t_ns_ += step_ns_;
  }
}

}  // namespace laprob::iiwa_sim
