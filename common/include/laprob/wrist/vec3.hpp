#pragma once
/// @file
/// A freestanding 3-vector (no Eigen, no heap), templated on the scalar. Used for points and
/// directions in the wrist base frame and for per-leg / per-motor triplets (q1, q2, q3).

#include <cmath>
#include <cstddef>

namespace laprob::wrist {

/// A 3-vector of T. Trivially copyable; `c[0..2]` are the components.
template <typename T>
struct Vec3 {
  T c[3];  ///< components (x, y, z) or (leg 1, leg 2, leg 3)

  /// The zero vector.
  constexpr Vec3() : c{T(0), T(0), T(0)} {}
  /// From three components.
  constexpr Vec3(T x, T y, T z) : c{x, y, z} {}

  /// Component i (0..2).
  constexpr T& operator[](std::size_t i) { return c[i]; }
  /// Component i (0..2).
  constexpr const T& operator[](std::size_t i) const { return c[i]; }
  /// First component.
  constexpr T x() const { return c[0]; }
  /// Second component.
  constexpr T y() const { return c[1]; }
  /// Third component.
  constexpr T z() const { return c[2]; }

  /// In-place sum.
  constexpr Vec3& operator+=(const Vec3& o) {
    c[0] += o.c[0];
    c[1] += o.c[1];
    c[2] += o.c[2];
    return *this;
  }
  /// In-place difference.
  constexpr Vec3& operator-=(const Vec3& o) {
    c[0] -= o.c[0];
    c[1] -= o.c[1];
    c[2] -= o.c[2];
    return *this;
  }
  /// In-place scaling.
  constexpr Vec3& operator*=(T k) {
    c[0] *= k;
    c[1] *= k;
    c[2] *= k;
    return *this;
  }
};

/// Sum.
template <typename T>
constexpr Vec3<T> operator+(Vec3<T> a, const Vec3<T>& b) {
  return a += b;
}
/// Difference.
template <typename T>
constexpr Vec3<T> operator-(Vec3<T> a, const Vec3<T>& b) {
  return a -= b;
}
/// Negation.
template <typename T>
constexpr Vec3<T> operator-(const Vec3<T>& a) {
  return Vec3<T>(-a.c[0], -a.c[1], -a.c[2]);
}
/// Scaling by a scalar on the right.
template <typename T>
constexpr Vec3<T> operator*(Vec3<T> a, T k) {
  return a *= k;
}
/// Scaling by a scalar on the left.
template <typename T>
constexpr Vec3<T> operator*(T k, Vec3<T> a) {
  return a *= k;
}

/// Dot product.
template <typename T>
constexpr T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a.c[0] * b.c[0] + a.c[1] * b.c[1] + a.c[2] * b.c[2];
}

/// Cross product a x b.
template <typename T>
constexpr Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return Vec3<T>(a.c[1] * b.c[2] - a.c[2] * b.c[1], a.c[2] * b.c[0] - a.c[0] * b.c[2],
                 a.c[0] * b.c[1] - a.c[1] * b.c[0]);
}

/// Scalar triple product a . (b x c) = det[a; b; c].
template <typename T>
constexpr T triple(const Vec3<T>& a, const Vec3<T>& b, const Vec3<T>& c) {
  return dot(a, cross(b, c));
}

/// Euclidean norm (overflow-safe hypot is not needed at wrist scales).
template <typename T>
inline T norm(const Vec3<T>& a) {
  return std::sqrt(dot(a, a));
}

/// Largest absolute component.
template <typename T>
inline T max_abs(const Vec3<T>& a) {
  const T x = std::abs(a.c[0]);
  const T y = std::abs(a.c[1]);
  const T z = std::abs(a.c[2]);
  return x > y ? (x > z ? x : z) : (y > z ? y : z);
}

/// a / |a|, or `fallback` when |a| is zero or not finite (never NaN).
template <typename T>
inline Vec3<T> normalized_or(const Vec3<T>& a, const Vec3<T>& fallback) {
  const T n = norm(a);
  if (!(n > T(0)) || !std::isfinite(n)) {
    return fallback;
  }
  return a * (T(1) / n);
}

/// Component-wise product (diag(a) b).
template <typename T>
constexpr Vec3<T> hadamard(const Vec3<T>& a, const Vec3<T>& b) {
  return Vec3<T>(a.c[0] * b.c[0], a.c[1] * b.c[1], a.c[2] * b.c[2]);
}

/// True when every component is finite.
template <typename T>
inline bool all_finite(const Vec3<T>& a) {
  return std::isfinite(a.c[0]) && std::isfinite(a.c[1]) && std::isfinite(a.c[2]);
}

}  // namespace laprob::wrist
