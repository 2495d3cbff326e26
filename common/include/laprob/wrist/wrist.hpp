#pragma once
/// @file
/// The whole freestanding wrist model (design.md sect. 4): include this for everything.
/// Namespace laprob::wrist; every function is templated on the scalar (float on the MCU,
/// double on the host); no heap, no exceptions, no RTTI, no I/O.

#include "laprob/wrist/actuation.hpp"
#include "laprob/wrist/forward_kinematics.hpp"
#include "laprob/wrist/geometry.hpp"
#include "laprob/wrist/inverse_kinematics.hpp"
#include "laprob/wrist/jacobian.hpp"
#include "laprob/wrist/leg.hpp"
#include "laprob/wrist/mat3.hpp"
#include "laprob/wrist/monitors.hpp"
#include "laprob/wrist/pose.hpp"
#include "laprob/wrist/scalar.hpp"
#include "laprob/wrist/statics.hpp"
#include "laprob/wrist/status.hpp"
#include "laprob/wrist/vec3.hpp"
