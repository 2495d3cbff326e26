#pragma once
/// Disturbance observer (DOB) and reaction force observer (RFOB) of one linear motor
/// (design.md sect. 5), implemented without differentiating the position twice.

#include "laprob/firmware/filter.hpp"
#include "laprob/firmware/friction.hpp"

namespace laprob::firmware {

/// Nominal plant and observer bandwidths.
struct ForceObserverConfig {
  float mass_kg = 0.05f;                  ///< m_n, nominal moving mass (slider + rods, reflected)
  float force_constant_N_per_A = 11.5f;   ///< K_fn, nominal force constant
  float dob_bandwidth_rad_per_s = 600.0f; ///< g_d
  float rfob_bandwidth_rad_per_s = 1200.0f;  ///< g_r, the force-estimate bandwidth
  float gravity_force_N = 0.0f;           ///< f_grav model along the motor axis (+ opposes +x)
  FrictionConfig friction;                ///< friction model subtracted by the RFOB
};

/// Observer state of one motor (telemetry sees all terms).
struct ForceObserverState {
  float dob_memory_N = 0.0f;    ///< w of the DOB filter
  float rfob_memory_N = 0.0f;   ///< w of the RFOB filter
  float disturbance_N = 0.0f;   ///< f_dis, total disturbance (everything but K_fn I - m_n x'')
  float friction_N = 0.0f;      ///< friction model at the measured velocity
  float external_N = 0.0f;      ///< f_ext, the reaction (external) force estimate
  float last_velocity_mps = 0.0f;  ///< x'_{k-1}
};

/// Precomputed observer coefficients (configure time).
struct ForceObserver {
  FirstOrderFilter dob;
  FirstOrderFilter rfob;
  float dob_momentum_gain_N_s_per_m = 0.0f;   ///< m_n * beta_d
  float rfob_momentum_gain_N_s_per_m = 0.0f;  ///< m_n * beta_r

  /// Coefficients for sample period `period_s`.
  static ForceObserver make(const ForceObserverConfig& config, float period_s);

  /// Restarts at rest at velocity `velocity_mps` with zero disturbance.
  void reset(ForceObserverState& state, float velocity_mps) const;

  /// One step. `current_A` is the current reference (or measurement), `velocity_mps` the
  /// pseudo-derivative velocity. Discretely this is exactly `LPF(K_fn I - m_n a_k)` with the
  /// backward-difference acceleration `a_k = (v_k - v_{k-1}) / T_s`, written as
  /// `w_k = w_{k-1} + alpha (K_fn I_k + m_n beta v_{k-1} - w_{k-1})`, `f = w_k - m_n beta v_k`
  /// (`beta = alpha / T_s`, the discrete form of `g/(s+g)(K_fn I + m_n g x') - m_n g x'`), so the
  /// velocity is never differenced. The RFOB subtracts the friction and gravity models inside
  /// the filter; its output is f_ext.
  void step(const ForceObserverConfig& config, ForceObserverState& state, float current_A,
            float velocity_mps) const;
};

}  // namespace laprob::firmware
