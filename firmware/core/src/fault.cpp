#include "laprob/firmware/fault.hpp"
#include "laprob/firmware/mode.hpp"

namespace laprob::firmware {

const char* fault_name(Fault fault) {
  switch (fault) {
    case Fault::kNone: return "none";
    case Fault::kCommandTimeout: return "command_timeout";
    case Fault::kStrokeLimit: return "stroke_limit";
    case Fault::kOverCurrent: return "over_current";
    case Fault::kFollowingError: return "following_error";
    case Fault::kUnreachableSetpoint: return "unreachable_setpoint";
    case Fault::kSingularSetpoint: return "singular_setpoint";
    case Fault::kInvalidSetpoint: return "invalid_setpoint";
    case Fault::kBusOff: return "bus_off";
    case Fault::kEncoderInvalid: return "encoder_invalid";
    case Fault::kAdcInvalid: return "adc_invalid";
    case Fault::kHomingFailed: return "homing_failed";
    case Fault::kHomingTimeout: return "homing_timeout";
    case Fault::kConfigInvalid: return "config_invalid";
    case Fault::kNotHomed: return "not_homed";
    case Fault::kCommError: return "comm_error";
  }
  return "unknown";
}

Fault FaultSet::first() const {
  for (uint8_t code = 1; code < kFaultCount; ++code) {
    if ((mask & (1u << code)) != 0) return static_cast<Fault>(code);
  }
  return Fault::kNone;
}

const char* mode_name(Mode mode) {
  switch (mode) {
    case Mode::kBoot: return "boot";
    case Mode::kDisabled: return "disabled";
    case Mode::kHoming: return "homing";
    case Mode::kEnabled: return "enabled";
    case Mode::kFault: return "fault";
    case Mode::kEstop: return "estop";
  }
  return "unknown";
}

}  // namespace laprob::firmware
