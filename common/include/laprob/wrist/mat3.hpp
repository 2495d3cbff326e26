#pragma once
/// @file
/// A freestanding 3x3 matrix with the few dense operations the wrist needs: products, transpose,
/// determinant, an inverse and a pivoted solve that report near-singular input instead of
/// producing inf/NaN, and singular values (cyclic Jacobi, fixed sweep cap) for conditioning.

#include <cmath>
#include <cstddef>
#include <limits>

#include "laprob/wrist/vec3.hpp"

namespace laprob::wrist {

/// A 3x3 matrix of T, row-major: `m[row][col]`.
template <typename T>
struct Mat3 {
  T m[3][3];  ///< entries, row-major

  /// The zero matrix.
  constexpr Mat3() : m{{T(0), T(0), T(0)}, {T(0), T(0), T(0)}, {T(0), T(0), T(0)}} {}

  /// Entry (r, c).
  constexpr T& operator()(std::size_t r, std::size_t c) { return m[r][c]; }
  /// Entry (r, c).
  constexpr const T& operator()(std::size_t r, std::size_t c) const { return m[r][c]; }

  /// Row r as a vector.
  constexpr Vec3<T> row(std::size_t r) const { return Vec3<T>(m[r][0], m[r][1], m[r][2]); }
  /// Column c as a vector.
  constexpr Vec3<T> col(std::size_t c) const { return Vec3<T>(m[0][c], m[1][c], m[2][c]); }
  /// Sets row r.
  constexpr void set_row(std::size_t r, const Vec3<T>& v) {
    m[r][0] = v[0];
    m[r][1] = v[1];
    m[r][2] = v[2];
  }
  /// Sets column c.
  constexpr void set_col(std::size_t c, const Vec3<T>& v) {
    m[0][c] = v[0];
    m[1][c] = v[1];
    m[2][c] = v[2];
  }

  /// The identity.
  static constexpr Mat3 identity() { return diagonal(Vec3<T>(T(1), T(1), T(1))); }
  /// diag(d).
  static constexpr Mat3 diagonal(const Vec3<T>& d) {
    Mat3 a;
    a.m[0][0] = d[0];
    a.m[1][1] = d[1];
    a.m[2][2] = d[2];
    return a;
  }
  /// The matrix with rows r0, r1, r2.
  static constexpr Mat3 from_rows(const Vec3<T>& r0, const Vec3<T>& r1, const Vec3<T>& r2) {
    Mat3 a;
    a.set_row(0, r0);
    a.set_row(1, r1);
    a.set_row(2, r2);
    return a;
  }
  /// The matrix with columns c0, c1, c2.
  static constexpr Mat3 from_cols(const Vec3<T>& c0, const Vec3<T>& c1, const Vec3<T>& c2) {
    Mat3 a;
    a.set_col(0, c0);
    a.set_col(1, c1);
    a.set_col(2, c2);
    return a;
  }
};

/// Matrix-vector product A v.
template <typename T>
constexpr Vec3<T> operator*(const Mat3<T>& a, const Vec3<T>& v) {
  return Vec3<T>(dot(a.row(0), v), dot(a.row(1), v), dot(a.row(2), v));
}

/// Matrix product A B.
template <typename T>
constexpr Mat3<T> operator*(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> p;
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) {
      p.m[r][c] = a.m[r][0] * b.m[0][c] + a.m[r][1] * b.m[1][c] + a.m[r][2] * b.m[2][c];
    }
  }
  return p;
}

/// Sum A + B.
template <typename T>
constexpr Mat3<T> operator+(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> s;
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) {
      s.m[r][c] = a.m[r][c] + b.m[r][c];
    }
  }
  return s;
}

/// Difference A - B.
template <typename T>
constexpr Mat3<T> operator-(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> s;
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) {
      s.m[r][c] = a.m[r][c] - b.m[r][c];
    }
  }
  return s;
}

/// Scaling k A.
template <typename T>
constexpr Mat3<T> operator*(T k, const Mat3<T>& a) {
  Mat3<T> s;
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) {
      s.m[r][c] = k * a.m[r][c];
    }
  }
  return s;
}

/// Transpose.
template <typename T>
constexpr Mat3<T> transpose(const Mat3<T>& a) {
  return Mat3<T>::from_cols(a.row(0), a.row(1), a.row(2));
}

/// Determinant.
template <typename T>
constexpr T det(const Mat3<T>& a) {
  return triple(a.row(0), a.row(1), a.row(2));
}

/// Largest absolute entry.
template <typename T>
inline T max_abs(const Mat3<T>& a) {
  const T r0 = max_abs(a.row(0));
  const T r1 = max_abs(a.row(1));
  const T r2 = max_abs(a.row(2));
  return r0 > r1 ? (r0 > r2 ? r0 : r2) : (r1 > r2 ? r1 : r2);
}

/// True when every entry is finite.
template <typename T>
inline bool all_finite(const Mat3<T>& a) {
  return all_finite(a.row(0)) && all_finite(a.row(1)) && all_finite(a.row(2));
}

/// Default relative singularity threshold for invert() and solve(): 1e3 machine epsilons.
template <typename T>
constexpr T kDefaultSingularTol = T(1000) * std::numeric_limits<T>::epsilon();

/// Hadamard ratio |det A| / (|a_0| |a_1| |a_2|) over the rows a_r: 1 for orthogonal rows, 0 for
/// singular A, in [0, 1], invariant to scaling the rows. Returns 0 when a row is zero.
template <typename T>
inline T hadamard_ratio(const Mat3<T>& a) {
  const T d = norm(a.row(0)) * norm(a.row(1)) * norm(a.row(2));
  if (!(d > T(0))) {
    return T(0);
  }
  return std::abs(det(a)) / d;
}

/// Singularity measure used by invert() and solve(): the larger of the row and the column
/// Hadamard ratios, so it is unaffected by scaling either the rows or the columns (Jacobians
/// with mixed units, e.g. m/rad next to m/m columns, are not mistaken for singular).
template <typename T>
inline T singularity_ratio(const Mat3<T>& a) {
  const T r = hadamard_ratio(a);
  const T c = hadamard_ratio(transpose(a));
  return r > c ? r : c;
}

/// Inverse by the adjugate. Returns false, leaving `inv` untouched, when A is not finite or its
/// singularity_ratio() is at most `rel_tol` (near-singular).
template <typename T>
inline bool invert(const Mat3<T>& a, Mat3<T>& inv, T rel_tol = kDefaultSingularTol<T>) {
  if (!all_finite(a) || !(singularity_ratio(a) > rel_tol)) {
    return false;
  }
  const Vec3<T> r0 = a.row(0);
  const Vec3<T> r1 = a.row(1);
  const Vec3<T> r2 = a.row(2);
  const Vec3<T> c0 = cross(r1, r2);
  const Vec3<T> c1 = cross(r2, r0);
  const Vec3<T> c2 = cross(r0, r1);
  const T inv_det = T(1) / dot(r0, c0);
  inv = Mat3<T>::from_cols(c0 * inv_det, c1 * inv_det, c2 * inv_det);
  return true;
}

/// Solves A x = b by Gaussian elimination with partial pivoting. Returns false, leaving `x`
/// untouched, when A or b is not finite or A is near-singular (singularity_ratio() <= rel_tol).
template <typename T>
inline bool solve(const Mat3<T>& a, const Vec3<T>& b, Vec3<T>& x, T rel_tol = kDefaultSingularTol<T>) {
  if (!all_finite(a) || !all_finite(b) || !(singularity_ratio(a) > rel_tol)) {
    return false;
  }
  T m[3][4];
  for (std::size_t r = 0; r < 3; ++r) {
    m[r][0] = a.m[r][0];
    m[r][1] = a.m[r][1];
    m[r][2] = a.m[r][2];
    m[r][3] = b[r];
  }
  for (std::size_t k = 0; k < 3; ++k) {
    std::size_t p = k;
    for (std::size_t r = k + 1; r < 3; ++r) {
      if (std::abs(m[r][k]) > std::abs(m[p][k])) {
        p = r;
      }
    }
    if (p != k) {
      for (std::size_t c = 0; c < 4; ++c) {
        const T t = m[k][c];
        m[k][c] = m[p][c];
        m[p][c] = t;
      }
    }
    if (!(std::abs(m[k][k]) > T(0))) {
      return false;
    }
    for (std::size_t r = k + 1; r < 3; ++r) {
      const T f = m[r][k] / m[k][k];
      for (std::size_t c = k; c < 4; ++c) {
        m[r][c] -= f * m[k][c];
      }
    }
  }
  Vec3<T> y;
  for (std::size_t kk = 3; kk-- > 0;) {
    T s = m[kk][3];
    for (std::size_t c = kk + 1; c < 3; ++c) {
      s -= m[kk][c] * y[c];
    }
    y[kk] = s / m[kk][kk];
  }
  if (!all_finite(y)) {
    return false;
  }
  x = y;
  return true;
}

/// Eigenvalues of a symmetric matrix (only the upper triangle is read), descending, by cyclic
/// Jacobi rotations: at most 12 sweeps of 3 rotations (deterministic; 3x3 converges in 4-6).
template <typename T>
inline Vec3<T> symmetric_eigenvalues(const Mat3<T>& s) {
  T a[3][3] = {{s.m[0][0], s.m[0][1], s.m[0][2]},
               {s.m[0][1], s.m[1][1], s.m[1][2]},
               {s.m[0][2], s.m[1][2], s.m[2][2]}};
  constexpr std::size_t kP[3] = {0, 0, 1};
  constexpr std::size_t kQ[3] = {1, 2, 2};
  for (int sweep = 0; sweep < 12; ++sweep) {
    const T off = std::abs(a[0][1]) + std::abs(a[0][2]) + std::abs(a[1][2]);
    const T diag = std::abs(a[0][0]) + std::abs(a[1][1]) + std::abs(a[2][2]);
    if (!(off > std::numeric_limits<T>::epsilon() * T(0.01) * diag)) {
      break;
    }
    for (std::size_t r = 0; r < 3; ++r) {
      const std::size_t p = kP[r];
      const std::size_t q = kQ[r];
      const T apq = a[p][q];
      if (!(std::abs(apq) > std::numeric_limits<T>::epsilon() * T(0.01) *
                                (std::abs(a[p][p]) + std::abs(a[q][q])))) {
        a[p][q] = T(0);
        a[q][p] = T(0);
        continue;
      }
      const T theta = (a[q][q] - a[p][p]) / (T(2) * apq);
      const T t = (theta >= T(0) ? T(1) : T(-1)) / (std::abs(theta) + std::sqrt(theta * theta + T(1)));
      const T c = T(1) / std::sqrt(t * t + T(1));
      const T sn = t * c;
      // A <- J^T A J with J the rotation in the (p, q) plane.
      for (std::size_t k = 0; k < 3; ++k) {
        const T akp = a[k][p];
        const T akq = a[k][q];
        a[k][p] = c * akp - sn * akq;
        a[k][q] = sn * akp + c * akq;
      }
      for (std::size_t k = 0; k < 3; ++k) {
        const T apk = a[p][k];
        const T aqk = a[q][k];
        a[p][k] = c * apk - sn * aqk;
        a[q][k] = sn * apk + c * aqk;
      }
    }
  }
  T e0 = a[0][0];
  T e1 = a[1][1];
  T e2 = a[2][2];
  if (e0 < e1) { const T t = e0; e0 = e1; e1 = t; }
  if (e1 < e2) { const T t = e1; e1 = e2; e2 = t; }
  if (e0 < e1) { const T t = e0; e0 = e1; e1 = t; }
  return Vec3<T>(e0, e1, e2);
}

/// Singular values of A, descending (square roots of the eigenvalues of A^T A; the smallest one
/// is accurate to about eps * sigma_max^2 / sigma_min, ample for monitoring).
template <typename T>
inline Vec3<T> singular_values(const Mat3<T>& a) {
  const Vec3<T> e = symmetric_eigenvalues(transpose(a) * a);
  return Vec3<T>(std::sqrt(e[0] > T(0) ? e[0] : T(0)), std::sqrt(e[1] > T(0) ? e[1] : T(0)),
                 std::sqrt(e[2] > T(0) ? e[2] : T(0)));
}

/// 2-norm condition number sigma_max / sigma_min; +infinity when A is singular or not finite.
template <typename T>
inline T condition_number(const Mat3<T>& a) {
  if (!all_finite(a)) {
    return std::numeric_limits<T>::infinity();
  }
  const Vec3<T> s = singular_values(a);
  if (!(s[2] > T(0))) {
    return std::numeric_limits<T>::infinity();
  }
  return s[0] / s[2];
}

}  // namespace laprob::wrist
