#pragma once
/// Per-motor position PID with velocity feed-forward, clamping anti-windup, output and slew limits.

namespace laprob::firmware {

/// PID gains and limits, read-only to the algorithm. Output is a motor force in newtons; the
/// controller turns it into a current with the force constant.
struct PidConfig {
  // Defaults tuned on the ports/sim plant (m = 0.05 kg): sqrt(kp/m) = 630 rad/s (100 Hz),
  // integral corner ki/kp = 50 rad/s; tests/firmware/test_motor_control.cpp states the result.
  float kp_N_per_m = 20000.0f;       ///< proportional gain on position error
  float ki_N_per_m_s = 1.0e6f;       ///< integral gain on position error
  float kd_N_s_per_m = 60.0f;        ///< derivative gain on velocity error (v_ref - v)
  float integrator_limit_N = 6.0f;   ///< |i term| never exceeds this
  float output_limit_N = 23.0f;      ///< |output| never exceeds this
  float slew_limit_N_per_s = 2.0e5f; ///< |d output / dt| never exceeds this (<= 0: no limit)
};

/// What the PID is asked to do this step.
struct PidCommand {
  float position_m = 0.0f;     ///< target position
  float velocity_mps = 0.0f;   ///< target velocity (velocity feed-forward into the D term)
  float feedforward_N = 0.0f;  ///< force added before limiting (friction, gravity models)
};

/// Mutable PID state; every intermediate term is kept for telemetry.
struct PidState {
  float error_m = 0.0f;         ///< position error, target - measured
  float error_rate_mps = 0.0f;  ///< velocity error, target - measured
  float p_N = 0.0f;             ///< proportional term
  float i_N = 0.0f;             ///< integral term (the integrator itself)
  float d_N = 0.0f;             ///< derivative term
  float ff_N = 0.0f;            ///< feed-forward term
  float unlimited_N = 0.0f;     ///< p + i + d + ff before the limits
  float output_N = 0.0f;        ///< output after output and slew limits
  bool output_limited = false;  ///< the output limit was active this step
  bool slew_limited = false;    ///< the slew limit was active this step
  bool windup_held = false;     ///< anti-windup held the integrator this step
};

/// Clears the integrator and sets the output memory (for bumpless (re)start) to `output_N`.
void pid_reset(PidState& state, float output_N = 0.0f);

/// One PID step at period `period_s`. Anti-windup by clamping: the integrator does not move further
/// in the direction that drives a saturated output, and it is bounded by `integrator_limit_N`.
/// Returns the limited output force.
float pid_update(const PidConfig& config, PidState& state, const PidCommand& command,
                 float position_m, float velocity_mps, float period_s);

}  // namespace laprob::firmware
