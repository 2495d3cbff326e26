#pragma once
// Shared helpers of the firmware tests: a lockstep simulation brought to a known state.

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "laprob/firmware/controller.hpp"
#include "laprob/firmware_sim/lockstep.hpp"

namespace laprob::firmware::test {

inline constexpr float kDeg = 0.017453292f;  // radians per degree
inline constexpr uint32_t kTicksPerSecond = 10000;

/// Boots, homes and (optionally) enables; fails the test if any step does not happen.
inline void home(sim::Lockstep& s) {
  s.run_until(10, [](sim::Lockstep&) { return false; });
  ASSERT_EQ(s.output().mode, Mode::kDisabled);
  s.request(ModeRequest::kHome);
  ASSERT_EQ(s.output().mode, Mode::kHoming);
  s.run_until(8 * kTicksPerSecond, [](sim::Lockstep& x) { return x.output().mode != Mode::kHoming; });
  ASSERT_EQ(s.output().mode, Mode::kDisabled) << "faults 0x" << std::hex << s.output().faults.mask;
  ASSERT_TRUE(s.output().homed);
}

inline void home_and_enable(sim::Lockstep& s) {
  home(s);
  s.request(ModeRequest::kEnable);
  ASSERT_EQ(s.output().mode, Mode::kEnabled);
  Setpoint sp;
  sp.pose = s.controller().config().homing.home_pose;
  s.stream(1000, sp);
  ASSERT_EQ(s.output().mode, Mode::kEnabled) << "faults 0x" << std::hex << s.output().faults.mask;
}

inline Setpoint home_setpoint(const sim::Lockstep& s) {
  Setpoint sp;
  sp.pose = const_cast<sim::Lockstep&>(s).controller().config().homing.home_pose;
  return sp;
}

inline bool drive_safe(const ControllerOutput& o) {
  return !o.drive.enable && o.drive.current_A[0] == 0.0f && o.drive.current_A[1] == 0.0f &&
         o.drive.current_A[2] == 0.0f;
}

/// Step-response figures of a sampled signal going from `start` to `target`.
struct StepFigures {
  float rise_time_s = -1.0f;     // 10 % -> 90 %
  float overshoot_pct = 0.0f;    // of the step size
  float final_error = 0.0f;      // |last - target|
};

/// Accumulates a step response sample by sample.
class StepMeter {
 public:
  StepMeter(float start, float target, float dt_s) : start_(start), target_(target), dt_(dt_s) {}
  void add(float y) {
    const float f = (y - start_) / (target_ - start_);
    if (t10_ < 0.0f && f >= 0.1f) t10_ = t_;
    if (t90_ < 0.0f && f >= 0.9f) t90_ = t_;
    if (f > peak_) peak_ = f;
    last_ = y;
    t_ += dt_;
  }
  StepFigures figures() const {
    StepFigures s;
    s.rise_time_s = (t10_ >= 0.0f && t90_ >= 0.0f) ? t90_ - t10_ : -1.0f;
    s.overshoot_pct = peak_ > 1.0f ? (peak_ - 1.0f) * 100.0f : 0.0f;
    s.final_error = std::fabs(last_ - target_);
    return s;
  }

 private:
  float start_, target_, dt_;
  float t_ = 0.0f, t10_ = -1.0f, t90_ = -1.0f, peak_ = 0.0f, last_ = 0.0f;
};

}  // namespace laprob::firmware::test
