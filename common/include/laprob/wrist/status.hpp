#pragma once
/// @file
/// The result code of every wrist-model function that can fail. No exceptions: a failing call
/// returns a Status and leaves its outputs untouched, so nothing downstream ever sees a NaN.

#include <cstdint>

namespace laprob::wrist {

/// Outcome of a wrist-model computation.
enum class Status : std::uint8_t {
  kOk = 0,              ///< success
  kOutOfRange,          ///< input not finite, or outside the configured task / motor range
  kLegUnreachable,      ///< a leg cannot reach the mid-plane (|k_i| > hypot(a_i, c)) or its
                        ///< margin is below the limit
  kCrankSingular,       ///< a slider-crank is at / beyond a dead centre (dq/db ~ 0, or the
                        ///< motor position is not attainable), or |dq/db| is below the limit
  kConstraintSingular,  ///< the three leg constraint lines (nearly) meet: torsion possible
  kJacobianSingular,    ///< a 3x3 map is near-singular (FK triangle of the spherical centres
                        ///< degenerate, or a Jacobian solve failed)
  kNotConverged,        ///< the Newton iteration cap was reached before the tolerance
};

/// A constant, NUL-terminated name for `s` (the enumerator without its `k`).
constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::kOk:
      return "Ok";
    case Status::kOutOfRange:
      return "OutOfRange";
    case Status::kLegUnreachable:
      return "LegUnreachable";
    case Status::kCrankSingular:
      return "CrankSingular";
    case Status::kConstraintSingular:
      return "ConstraintSingular";
    case Status::kJacobianSingular:
      return "JacobianSingular";
    case Status::kNotConverged:
      return "NotConverged";
  }
  return "Unknown";
}

}  // namespace laprob::wrist
