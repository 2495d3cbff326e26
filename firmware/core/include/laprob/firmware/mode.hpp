#pragma once
/// The wrist controller's mode state machine.

#include <cstdint>

namespace laprob::firmware {

/// Controller mode. Legal transitions (anything else is refused and counted):
///  - kBoot     -> kDisabled  after the first tick with valid sensors and a valid configuration;
///                 -> kFault when the configuration or first sample is invalid.
///  - kDisabled -> kHoming    on ModeRequest::kHome.
///              -> kEnabled   on ModeRequest::kEnable, only if homed (else Fault::kNotHomed).
///  - kHoming   -> kDisabled  when every motor found its stop and the wrist settled at the home
///                            pose (homed), or on ModeRequest::kDisable.
///  - kEnabled  -> kDisabled  on ModeRequest::kDisable.
///  - any of kBoot/kDisabled/kHoming/kEnabled -> kFault on any fault (latched).
///  - kFault    -> kDisabled  on ModeRequest::kClearFault, only if no latched fault is still active.
///  - any       -> kEstop     on ModeRequest::kEstop or the e-stop input (latched).
///  - kEstop    -> kDisabled  on ModeRequest::kClearFault, only with the e-stop input released and
///                            no latched fault still active (-> kFault if faults stay latched).
/// These are the transitions of laprob::protocol::WristState that the host relies on.
/// Only kHoming and kEnabled drive the motors; every other mode is the safe state (zero current,
/// drive disabled).
enum class Mode : uint8_t {
  kBoot = 0,      ///< power-up, waiting for the first valid sample
  kDisabled = 1,  ///< safe state, ready
  kHoming = 2,    ///< finding the hard stops, then moving to the home pose
  kEnabled = 3,   ///< tracking setpoints
  kFault = 4,     ///< safe state, latched until a successful clear
  kEstop = 5,     ///< safe state, latched until an e-stop reset
};

/// What the host asks the mode machine to do (one request per command).
enum class ModeRequest : uint8_t {
  kNone = 0,        ///< keep the mode (a setpoint-only command)
  kDisable = 1,     ///< go to kDisabled
  kEnable = 2,      ///< go to kEnabled (needs homing done)
  kHome = 3,        ///< start homing
  kClearFault = 4,  ///< leave kFault / kEstop when the causes are gone
  kEstop = 5,       ///< latch kEstop
};

/// Human-readable mode name (static string).
const char* mode_name(Mode mode);

}  // namespace laprob::firmware
