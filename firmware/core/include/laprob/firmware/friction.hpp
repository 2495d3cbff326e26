#pragma once
/// Friction model of a linear motor: smoothed Coulomb plus viscous (design.md sect. 5).

namespace laprob::firmware {

/// Friction parameters, identified from constant-velocity free-motion sweeps.
struct FrictionConfig {
  float coulomb_N = 0.3f;            ///< F_c, Coulomb friction level
  float viscous_N_s_per_m = 2.0f;    ///< B, viscous coefficient
  float smoothing_mps = 1.0e-3f;     ///< v_e, tanh smoothing velocity (> 0)
};

/// tanh by the rational approximation `x (27 + x^2) / (27 + 9 x^2)`, exactly +-1 for |x| >= 3:
/// odd, monotonic, continuous, max abs error 0.024 (near |x| = 1.9). libm's tanhf costs ~110
/// instructions and was 40 % of the 10 kHz step; this is ~10. Good enough for a friction model.
inline float fast_tanh(float x) {
  if (x >= 3.0f) return 1.0f;
  if (x <= -3.0f) return -1.0f;
  const float x2 = x * x;
  return x * (27.0f + x2) / (27.0f + 9.0f * x2);
}

/// `F_c tanh(v / v_e) + B v`, the force friction opposes motion with (sign of v).
inline float friction_force_N(const FrictionConfig& config, float velocity_mps) {
  return config.coulomb_N * fast_tanh(velocity_mps / config.smoothing_mps) +
         config.viscous_N_s_per_m * velocity_mps;
}

}  // namespace laprob::firmware
