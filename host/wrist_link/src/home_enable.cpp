#include "laprob/wrist_link/home_enable.hpp"

namespace laprob::wrist_link {

namespace p = laprob::protocol;

const char* to_string(ProcedurePhase phase) {
  switch (phase) {
    case ProcedurePhase::kIdle: return "idle";
    case ProcedurePhase::kWaitOnline: return "wait-online";
    case ProcedurePhase::kClearFault: return "clear-fault";
    case ProcedurePhase::kDisable: return "disable";
    case ProcedurePhase::kHome: return "home";
    case ProcedurePhase::kHoming: return "homing";
    case ProcedurePhase::kEnable: return "enable";
    case ProcedurePhase::kDone: return "done";
    case ProcedurePhase::kFailed: return "failed";
  }
  return "?";
}

const char* to_string(ProcedureError error) {
  switch (error) {
    case ProcedureError::kNone: return "none";
    case ProcedureError::kNodeOffline: return "node-offline";
    case ProcedureError::kClearFaultRefused: return "clear-fault-refused";
    case ProcedureError::kDisableRefused: return "disable-refused";
    case ProcedureError::kHomeRefused: return "home-refused";
    case ProcedureError::kHomingFailed: return "homing-failed";
    case ProcedureError::kHomingTimeout: return "homing-timeout";
    case ProcedureError::kEnableRefused: return "enable-refused";
    case ProcedureError::kTooManyRestarts: return "too-many-restarts";
  }
  return "?";
}

void HomeThenEnable::start(const WristLink& link, std::int64_t now_ns) {
  error_ = ProcedureError::kNone;
  fault_ = p::FaultCode::kNone;
  restarts_ = 0;
  link_restarts_ = link.state().restarts;
  started_ns_ = now_ns;
  finished_ns_ = 0;
  enter(ProcedurePhase::kWaitOnline, now_ns);
}

void HomeThenEnable::enter(ProcedurePhase phase, std::int64_t now_ns) {
  phase_ = phase;
  phase_ns_ = now_ns;
  attempts_ = 0;
  if (phase == ProcedurePhase::kDone) finished_ns_ = now_ns;
}

void HomeThenEnable::fail(ProcedureError error, p::FaultCode fault, std::int64_t now_ns) {
  error_ = error;
  fault_ = fault;
  phase_ = ProcedurePhase::kFailed;
  finished_ns_ = now_ns;
}

void HomeThenEnable::send(WristLink& link, p::Command command, std::int64_t now_ns) {
  link.command(command);
  command_ns_ = now_ns;
  ++attempts_;
}

bool HomeThenEnable::retry(WristLink& link, p::Command command, ProcedureError error, std::int64_t now_ns) {
  if (since(command_ns_, now_ns) < config_.ack_timeout_s) return true;
  if (attempts_ >= config_.max_attempts) {
    fail(error, link.state().fault(), now_ns);
    return false;
  }
  send(link, command, now_ns);
  return true;
}

void HomeThenEnable::from_state(WristLink& link, std::int64_t now_ns) {
  switch (link.state().mode()) {
    case p::WristState::kFault:
    case p::WristState::kEStop:
      enter(ProcedurePhase::kClearFault, now_ns);
      send(link, p::Command::kClearFault, now_ns);
      break;
    case p::WristState::kEnabled:
    case p::WristState::kHoming:
      enter(ProcedurePhase::kDisable, now_ns);
      send(link, p::Command::kDisable, now_ns);
      break;
    case p::WristState::kDisabled:
      // The watchdog runs while homing: keep a command stream going from here on. The home pose,
      // whatever the caller streamed before: homing ends there, and Enable must not find an old
      // setpoint elsewhere to move to.
      link.set_setpoint(config_.hold);
      enter(ProcedurePhase::kHome, now_ns);
      send(link, p::Command::kHome, now_ns);
      break;
    case p::WristState::kBoot:
      break;  // wait for the self test to end
  }
}

ProcedurePhase HomeThenEnable::step(WristLink& link, std::int64_t now_ns) {
  if (!running()) return phase_;
  const NodeState& s = link.state();
  if (s.restarts != link_restarts_) {
    link_restarts_ = s.restarts;
    if (++restarts_ > config_.max_restarts) {
      fail(ProcedureError::kTooManyRestarts, p::FaultCode::kNone, now_ns);
      return phase_;
    }
    enter(ProcedurePhase::kWaitOnline, now_ns);  // the reference is gone: start over
  }
  const p::WristState mode = s.mode();
  switch (phase_) {
    case ProcedurePhase::kWaitOnline:
      if (s.online && s.heartbeat.valid) {
        from_state(link, now_ns);
      } else if (since(phase_ns_, now_ns) > config_.online_timeout_s) {
        fail(ProcedureError::kNodeOffline, p::FaultCode::kNone, now_ns);
      }
      break;
    case ProcedurePhase::kClearFault:
      if (mode == p::WristState::kDisabled) {
        from_state(link, now_ns);
      } else {
        retry(link, p::Command::kClearFault, ProcedureError::kClearFaultRefused, now_ns);
      }
      break;
    case ProcedurePhase::kDisable:
      if (mode == p::WristState::kDisabled) {
        from_state(link, now_ns);
      } else if (mode == p::WristState::kFault || mode == p::WristState::kEStop) {
        from_state(link, now_ns);
      } else {
        retry(link, p::Command::kDisable, ProcedureError::kDisableRefused, now_ns);
      }
      break;
    case ProcedurePhase::kHome:
      if (mode == p::WristState::kHoming) {
        enter(ProcedurePhase::kHoming, now_ns);
      } else if (mode == p::WristState::kFault || mode == p::WristState::kEStop) {
        fail(ProcedureError::kHomingFailed, s.fault(), now_ns);
      } else {
        retry(link, p::Command::kHome, ProcedureError::kHomeRefused, now_ns);
      }
      break;
    case ProcedurePhase::kHoming:
      if (mode == p::WristState::kFault || mode == p::WristState::kEStop) {
        fail(ProcedureError::kHomingFailed, s.fault(), now_ns);
      } else if (mode == p::WristState::kDisabled && s.homed) {
        link.set_setpoint(config_.hold);
        enter(ProcedurePhase::kEnable, now_ns);
        send(link, p::Command::kEnable, now_ns);
      } else if (since(phase_ns_, now_ns) > config_.homing_timeout_s) {
        fail(ProcedureError::kHomingTimeout, s.fault(), now_ns);
      }
      break;
    case ProcedurePhase::kEnable:
      if (mode == p::WristState::kEnabled) {
        enter(ProcedurePhase::kDone, now_ns);
      } else if (mode == p::WristState::kFault || mode == p::WristState::kEStop) {
        fail(ProcedureError::kEnableRefused, s.fault(), now_ns);
      } else {
        retry(link, p::Command::kEnable, ProcedureError::kEnableRefused, now_ns);
      }
      break;
    default:
      break;
  }
  return phase_;
}

}  // namespace laprob::wrist_link
