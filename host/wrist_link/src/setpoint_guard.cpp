#include "laprob/wrist_link/setpoint_guard.hpp"

#include <cmath>

#include "laprob/protocol/message_table.hpp"
#include "laprob/protocol/parameters.hpp"

namespace laprob::wrist_link {

namespace p = laprob::protocol;

namespace {

double parameter_default(p::ParamId id) {
  return static_cast<double>(p::find_parameter(static_cast<std::uint8_t>(id))->default_value);
}

// Index of the first non-E2E signal of the Setpoint table entry (CRC and counter come first).
constexpr std::uint8_t kFirstSignal = 2;

}  // namespace

SetpointLimits default_setpoint_limits() {
  SetpointLimits l;
  l.max_bend_rad = parameter_default(p::ParamId::kMaxBend);
  l.min_thrust_m = parameter_default(p::ParamId::kThrustMin);
  l.max_thrust_m = parameter_default(p::ParamId::kThrustMax);
  l.min_grip_rad = parameter_default(p::ParamId::kGripMin);
  l.max_grip_rad = parameter_default(p::ParamId::kGripMax);
  return l;
}

const char* to_string(SetpointCheck check) {
  switch (check) {
    case SetpointCheck::kOk: return "ok";
    case SetpointCheck::kNotFinite: return "not-finite";
    case SetpointCheck::kOutsideProtocol: return "outside-protocol";
    case SetpointCheck::kOutsideWorkspace: return "outside-workspace";
  }
  return "?";
}

SetpointCheck check_setpoint(const p::Setpoint<double>& sp, const SetpointLimits& limits,
                             const char** field) {
  const char* ignored = nullptr;
  const char*& name = field != nullptr ? *field : ignored;
  name = nullptr;
  const p::MessageDef& m = p::message_def(p::MsgId::kSetpoint);
  const double values[] = {sp.pitch_rad, sp.yaw_rad, sp.thrust_m, sp.grip_rad};
  for (std::uint8_t i = 0; i < 4; ++i) {
    if (!std::isfinite(values[i])) {
      name = m.signals[kFirstSignal + i].name;
      return SetpointCheck::kNotFinite;
    }
  }
  // The table's [min, max] is exactly what the codec represents without saturating.
  for (std::uint8_t i = 0; i < 4; ++i) {
    const p::SignalDef& s = m.signals[kFirstSignal + i];
    if (values[i] < s.min || values[i] > s.max) {
      name = s.name;
      return SetpointCheck::kOutsideProtocol;
    }
  }
  if (std::hypot(sp.pitch_rad, sp.yaw_rad) > limits.max_bend_rad) {
    name = "Bend";
    return SetpointCheck::kOutsideWorkspace;
  }
  if (sp.thrust_m < limits.min_thrust_m || sp.thrust_m > limits.max_thrust_m) {
    name = "Thrust";
    return SetpointCheck::kOutsideWorkspace;
  }
  if (sp.grip_rad < limits.min_grip_rad || sp.grip_rad > limits.max_grip_rad) {
    name = "Grip";
    return SetpointCheck::kOutsideWorkspace;
  }
  return SetpointCheck::kOk;
}

}  // namespace laprob::wrist_link
