#include "laprob/firmware/pid.hpp"

namespace laprob::firmware {
namespace {

float clamp_abs(float value, float limit) {
  if (value > limit) return limit;
  if (value < -limit) return -limit;
  return value;
}

}  // namespace

void pid_reset(PidState& state, float output_N) {
  state = PidState{};
  state.output_N = output_N;
}

float pid_update(const PidConfig& config, PidState& state, const PidCommand& command,
                 float position_m, float velocity_mps, float period_s) {
  state.error_m = command.position_m - position_m;
  state.error_rate_mps = command.velocity_mps - velocity_mps;
  state.p_N = config.kp_N_per_m * state.error_m;
  state.d_N = config.kd_N_s_per_m * state.error_rate_mps;
  state.ff_N = command.feedforward_N;

  // Clamping anti-windup: integrate tentatively, keep it only if the output is not saturated
  // or the error pulls it back out of saturation.
  const float i_candidate =
      clamp_abs(state.i_N + config.ki_N_per_m_s * state.error_m * period_s, config.integrator_limit_N);
  const float unlimited_candidate = state.p_N + i_candidate + state.d_N + state.ff_N;
  const bool saturating = (unlimited_candidate > config.output_limit_N && state.error_m > 0.0f) ||
                          (unlimited_candidate < -config.output_limit_N && state.error_m < 0.0f);
  state.windup_held = saturating;
  if (!saturating) state.i_N = i_candidate;

  state.unlimited_N = state.p_N + state.i_N + state.d_N + state.ff_N;
  float out = clamp_abs(state.unlimited_N, config.output_limit_N);
  state.output_limited = out != state.unlimited_N;

  state.slew_limited = false;
  if (config.slew_limit_N_per_s > 0.0f) {
    const float max_step_N = config.slew_limit_N_per_s * period_s;
    const float step_N = out - state.output_N;
    if (step_N > max_step_N) {
      out = state.output_N + max_step_N;
      state.slew_limited = true;
    } else if (step_N < -max_step_N) {
      out = state.output_N - max_step_N;
      state.slew_limited = true;
    }
  }
  state.output_N = out;
  return out;
}

}  // namespace laprob::firmware
