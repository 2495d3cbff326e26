#pragma once
/// First-order discrete filters of the force-observer family (design.md sect. 5).

#include <cmath>

namespace laprob::firmware {

/// Discrete first-order low-pass `y_k = y_{k-1} + alpha (u_k - y_{k-1})`, `alpha = 1 - exp(-g T_s)`.
/// The coefficient is computed once by `make()` (configure time), never per step.
struct FirstOrderFilter {
  float alpha = 1.0f;  ///< 1 - exp(-g T_s), in (0, 1]
  float period_s = 1.0f;  ///< sample period T_s the coefficient was made for
  float rate_per_s = 1.0f;  ///< 1 / T_s, kept so that no step divides

  /// Coefficient for cutoff `g_rad_per_s` at sample period `period_s`; g <= 0 gives a pass-through.
  static FirstOrderFilter make(float g_rad_per_s, float period_s) {
    FirstOrderFilter f;
    f.period_s = period_s;
    f.rate_per_s = 1.0f / period_s;
    f.alpha = g_rad_per_s > 0.0f ? 1.0f - std::exp(-g_rad_per_s * period_s) : 1.0f;
    return f;
  }

  /// One step: updates `y` in place from input `u` and returns it.
  float step(float& y, float u) const {
    y += alpha * (u - y);
    return y;
  }

  /// The effective derivative gain `alpha / T_s` (-> g for g T_s << 1) used by the observers.
  float beta_per_s() const { return alpha * rate_per_s; }
};

/// State of a pseudo-derivative (one per signal).
struct PseudoDerivativeState {
  float filtered = 0.0f;  ///< low-passed input (x_f)
  float rate = 0.0f;      ///< last output (dx/dt estimate)
  bool primed = false;    ///< false until the first sample set `filtered`
};

/// Pseudo-derivative `g_v s/(s + g_v) x`: the backward difference of the low-passed input,
/// `v_k = (x_f,k - x_f,k-1) / T_s`. This is the filter above followed by an exact difference, so a
/// ramp gives its slope without the `g T_s / 2` bias of `g (x - x_f)`.
struct PseudoDerivative {
  FirstOrderFilter filter;

  static PseudoDerivative make(float g_rad_per_s, float period_s) {
    return PseudoDerivative{FirstOrderFilter::make(g_rad_per_s, period_s)};
  }

  /// Resets to a signal resting at `x` (zero rate).
  static void reset(PseudoDerivativeState& s, float x) {
    s.filtered = x;
    s.rate = 0.0f;
    s.primed = true;
  }

  /// One step with new sample `x`; returns the rate estimate.
  float step(PseudoDerivativeState& s, float x) const {
    if (!s.primed) {
      reset(s, x);
      return 0.0f;
    }
    const float previous = s.filtered;
    filter.step(s.filtered, x);
    s.rate = (s.filtered - previous) * filter.rate_per_s;
    return s.rate;
  }
};

}  // namespace laprob::firmware
