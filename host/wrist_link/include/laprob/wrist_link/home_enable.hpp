#pragma once
/// @file "Home, then enable": the procedure that brings a wrist node from any state to Enabled with a
/// fresh homing reference, with a timeout on every step. A plain state machine advanced once per
/// host cycle after WristLink::update(); it only queues mode commands and reads NodeState.
///
///   WaitOnline -> (Fault/EStop: ClearFault) -> (Enabled/Homing: Disable) -> Home -> Homing -> Enable -> Done
///
/// A node restart during the procedure starts it over (the reference is gone); a command the node
/// does not act on within ack_timeout_s is sent again, max_attempts times in all.

#include <cstdint>

#include "laprob/protocol/enums.hpp"
#include "laprob/protocol/messages.hpp"
#include "laprob/wrist_link/wrist_link.hpp"

namespace laprob::wrist_link {

/// Timeouts and the setpoint held while homing.
struct HomeEnableConfig {
  double online_timeout_s = 1.0;  ///< the node must be online (heartbeats) within this long
  double ack_timeout_s = 0.2;     ///< a commanded state must show in a heartbeat within this long
  int max_attempts = 3;           ///< sends of one command before the step fails
  /// Homing -> homed within this long (the firmware's own HomingTimeout is 10 s; the simulated
  /// wrist homes in about 1 s).
  double homing_timeout_s = 12.0;
  int max_restarts = 2;  ///< node restarts tolerated (each starts the procedure over)
  /// Streamed from the Home command on, replacing the caller's setpoint (the watchdog needs a
  /// command stream while homing, and Enable must find the setpoint where homing left the wrist):
  /// the firmware's home pose, w = 0, s = 6.45 mm. After kDone the caller streams its own.
  protocol::Setpoint<double> hold{0.0, 0.0, 6.45e-3, 0.0};
};

/// Where the procedure is.
enum class ProcedurePhase : std::uint8_t {
  kIdle,        ///< not started
  kWaitOnline,  ///< waiting for heartbeats (and for Boot to end)
  kClearFault,  ///< ClearFault sent, waiting for Disabled
  kDisable,     ///< Disable sent, waiting for Disabled
  kHome,        ///< Home sent, waiting for Homing
  kHoming,      ///< homing, waiting for Disabled with a valid pose
  kEnable,      ///< Enable sent, waiting for Enabled
  kDone,        ///< Enabled with a fresh reference
  kFailed,      ///< gave up: error() says why
};

/// Why the procedure failed.
enum class ProcedureError : std::uint8_t {
  kNone,
  kNodeOffline,        ///< no heartbeat within online_timeout_s
  kClearFaultRefused,  ///< the fault stayed (its cause is still present: fault())
  kDisableRefused,     ///< the node did not disable
  kHomeRefused,        ///< the node did not start homing
  kHomingFailed,       ///< a fault during homing (fault())
  kHomingTimeout,      ///< homing took longer than homing_timeout_s
  kEnableRefused,      ///< the node did not enable (fault() if it faulted)
  kTooManyRestarts,    ///< the node restarted more than max_restarts times
};

/// Short stable names.
const char* to_string(ProcedurePhase phase);
const char* to_string(ProcedureError error);

/// The procedure.
class HomeThenEnable {
 public:
  explicit HomeThenEnable(const HomeEnableConfig& config = HomeEnableConfig{}) : config_(config) {}

  /// (Re)starts the procedure at host time `now_ns` for the node of `link`.
  void start(const WristLink& link, std::int64_t now_ns);
  /// Advances the procedure; call once per cycle after link.update(now_ns). Returns the phase.
  ProcedurePhase step(WristLink& link, std::int64_t now_ns);

  ProcedurePhase phase() const { return phase_; }
  ProcedureError error() const { return error_; }
  /// The node's fault when the procedure failed on one (kNone otherwise).
  protocol::FaultCode fault() const { return fault_; }
  bool running() const { return phase_ != ProcedurePhase::kIdle && !done() && !failed(); }
  bool done() const { return phase_ == ProcedurePhase::kDone; }
  bool failed() const { return phase_ == ProcedurePhase::kFailed; }
  /// Node restarts the procedure has gone through.
  int restarts() const { return restarts_; }
  /// Host time the procedure started / finished (0 while running).
  std::int64_t started_ns() const { return started_ns_; }
  std::int64_t finished_ns() const { return finished_ns_; }

 private:
  void enter(ProcedurePhase phase, std::int64_t now_ns);
  void send(WristLink& link, protocol::Command command, std::int64_t now_ns);
  bool retry(WristLink& link, protocol::Command command, ProcedureError error, std::int64_t now_ns);
  void fail(ProcedureError error, protocol::FaultCode fault, std::int64_t now_ns);
  void from_state(WristLink& link, std::int64_t now_ns);
  double since(std::int64_t t_ns, std::int64_t now_ns) const { return static_cast<double>(now_ns - t_ns) * 1e-9; }

  HomeEnableConfig config_;
  ProcedurePhase phase_ = ProcedurePhase::kIdle;
  ProcedureError error_ = ProcedureError::kNone;
  protocol::FaultCode fault_ = protocol::FaultCode::kNone;
  std::int64_t phase_ns_ = 0;
  std::int64_t command_ns_ = 0;
  std::int64_t started_ns_ = 0;
  std::int64_t finished_ns_ = 0;
  int attempts_ = 0;
  int restarts_ = 0;
  std::uint32_t link_restarts_ = 0;
};

}  // namespace laprob::wrist_link
