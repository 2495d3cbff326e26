#pragma once
/// @file
/// Scalar helpers for the wrist model: constants and the smooth "sin(x)/x"-type functions that
/// keep the tilt (rotation-vector) coordinates regular at zero bend.
///
/// Freestanding: only <cmath> and <limits>. Every function is templated on the scalar `T`
/// (float on the Cortex-M4F, double on the host) and never promotes a float to double: constants
/// are written `T(...)` and the <cmath> calls take `T` arguments only.

#include <cmath>
#include <limits>

namespace laprob::wrist {

/// pi in the scalar type.
template <typename T>
constexpr T kPi = T(3.14159265358979323846);

/// Degrees to radians.
template <typename T>
constexpr T deg_to_rad(T deg) {
  return deg * (kPi<T> / T(180));
}

/// Radians to degrees.
template <typename T>
constexpr T rad_to_deg(T rad) {
  return rad * (T(180) / kPi<T>);
}

/// x squared.
template <typename T>
constexpr T sq(T x) {
  return x * x;
}

/// x clamped to [lo, hi] (NaN passes through as NaN; callers test finiteness first).
template <typename T>
constexpr T clamp(T x, T lo, T hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

/// True when x is neither NaN nor infinite.
template <typename T>
inline bool is_finite(T x) {
  return std::isfinite(x);
}

/// The machine epsilon of T.
template <typename T>
constexpr T eps() {
  return std::numeric_limits<T>::epsilon();
}

/// Angle wrapped to [-pi, pi] (IEEE remainder, exact, no loop).
template <typename T>
inline T wrap_angle(T a_rad) {
  return std::remainder(a_rad, T(2) * kPi<T>);
}

/// sin(x)/x, smooth through x = 0 (value 1). Accurate to a few ulp for all finite x.
template <typename T>
inline T sin_over_x(T x) {
  const T x2 = x * x;
  if (std::abs(x) < T(1e-3)) {
    // 1 - x^2/6 + x^4/120; the next term is below 2e-22 here.
    return T(1) - x2 / T(6) * (T(1) - x2 / T(20));
  }
  return std::sin(x) / x;
}

/// (x cos(x) - sin(x)) / x^3, smooth through x = 0 (value -1/3). It is the derivative of
/// sin(x)/x divided by x. A Taylor series for |x| < 1 (no cancellation; truncation below 4e-19
/// relative), the direct formula beyond.
template <typename T>
inline T sinc_derivative_over_x(T x) {
  const T x2 = x * x;
  if (std::abs(x) < T(1)) {
    // sum_{k>=1} (-1)^k 2k x^(2k-2) / (2k+1)!, k = 1..9, Horner in x^2.
    T acc = T(18.0 / 121645100408832000.0);       // k = 9: +18/19!
    acc = T(-16.0 / 355687428096000.0) + x2 * acc;  // k = 8
    acc = T(14.0 / 1307674368000.0) + x2 * acc;     // k = 7
    acc = T(-12.0 / 6227020800.0) + x2 * acc;       // k = 6
    acc = T(10.0 / 39916800.0) + x2 * acc;          // k = 5
    acc = T(-8.0 / 362880.0) + x2 * acc;            // k = 4
    acc = T(6.0 / 5040.0) + x2 * acc;               // k = 3
    acc = T(-4.0 / 120.0) + x2 * acc;               // k = 2
    acc = T(2.0 / 6.0) + x2 * acc;                  // k = 1 (sign fixed below)
    return -acc;
  }
  return (x * std::cos(x) - std::sin(x)) / (x2 * x);
}

}  // namespace laprob::wrist
