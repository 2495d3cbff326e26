#include "laprob/firmware/force_observer.hpp"

namespace laprob::firmware {

ForceObserver ForceObserver::make(const ForceObserverConfig& config, float period_s) {
  ForceObserver o;
  o.dob = FirstOrderFilter::make(config.dob_bandwidth_rad_per_s, period_s);
  o.rfob = FirstOrderFilter::make(config.rfob_bandwidth_rad_per_s, period_s);
  o.dob_momentum_gain_N_s_per_m = config.mass_kg * o.dob.beta_per_s();
  o.rfob_momentum_gain_N_s_per_m = config.mass_kg * o.rfob.beta_per_s();
  return o;
}

void ForceObserver::reset(ForceObserverState& state, float velocity_mps) const {
  state = ForceObserverState{};
  state.last_velocity_mps = velocity_mps;
  state.dob_memory_N = dob_momentum_gain_N_s_per_m * velocity_mps;
  state.rfob_memory_N = rfob_momentum_gain_N_s_per_m * velocity_mps;
}

void ForceObserver::step(const ForceObserverConfig& config, ForceObserverState& state,
                         float current_A, float velocity_mps) const {
  const float drive_N = config.force_constant_N_per_A * current_A;
  state.friction_N = friction_force_N(config.friction, velocity_mps);

  dob.step(state.dob_memory_N, drive_N + dob_momentum_gain_N_s_per_m * state.last_velocity_mps);
  state.disturbance_N = state.dob_memory_N - dob_momentum_gain_N_s_per_m * velocity_mps;

  rfob.step(state.rfob_memory_N, drive_N - state.friction_N - config.gravity_force_N +
                                     rfob_momentum_gain_N_s_per_m * state.last_velocity_mps);
  state.external_N = state.rfob_memory_N - rfob_momentum_gain_N_s_per_m * velocity_mps;

  state.last_velocity_mps = velocity_mps;
}

}  // namespace laprob::firmware
