#pragma once
/// The CAN adapter: laprob::protocol frames <-> the controller's command input and telemetry.
///
/// Receive: every frame goes through the protocol's E2E Receiver (identity, direction, DLC, CRC,
/// ranges, rolling counter); only accepted ModeCommand / Setpoint frames become controller commands
/// and kick the watchdog (an authentic EStop or Disable with only a counter fault is honoured too:
/// it only makes the node safer). Everything rejected is counted and causes no motion; a run of
/// `max_consecutive_rejects` rejections raises Fault::kCommError. ParamWrite / ParamReadRequest
/// frames are answered with a ParamResponse (writes only in a safe mode).
/// Transmit: Heartbeat, JointState, TipForce, MotorPosition, MotorCurrent and Version at the
/// periods of the protocol's message table, each in its own tick phase (no bursts).

#include <cstdint>

#include "laprob/firmware/board.hpp"
#include "laprob/firmware/controller.hpp"
#include "laprob/protocol/enums.hpp"
#include "laprob/protocol/parameters.hpp"
#include "laprob/protocol/receiver.hpp"
#include "laprob/protocol/transmitter.hpp"

namespace laprob::firmware {

/// Adapter settings.
struct CanInterfaceConfig {
  uint8_t node_id = protocol::kDefaultNodeId;  ///< this wrist's node ID (1..15)
  uint8_t max_consecutive_rejects = 8;        ///< Fault::kCommError after this many rejections in a row
  protocol::E2eConfig e2e;                    ///< receiver E2E settings (parameter E2eMaxDeltaCounter)
  float fast_period_s = 1.0e-4f;              ///< tick period (to turn table periods into ticks)
  uint8_t firmware_major = 0;                 ///< reported in Version
  uint8_t firmware_minor = 1;                 ///< reported in Version
  uint8_t firmware_patch = 0;                 ///< reported in Version
  uint32_t git_hash = 0;                      ///< reported in Version (24 bits)
  float grip_min_rad = 0.0f;                  ///< parameter GripMin: setpoint grip clamped to it
  float grip_max_rad = 1.0f;                  ///< parameter GripMax
};

/// What the adapter counted (telemetry and tests).
struct CanInterfaceStats {
  uint32_t accepted = 0;          ///< frames accepted and used
  uint32_t rejected = 0;          ///< frames rejected by the receiver (all reasons)
  uint32_t ignored = 0;           ///< frames for other nodes, or accepted but not for us to act on
  uint32_t setpoints = 0;         ///< accepted setpoints
  uint32_t mode_commands = 0;     ///< accepted mode commands
  uint32_t param_requests = 0;    ///< parameter reads and writes answered
  uint32_t tx_frames = 0;         ///< frames handed to the board
  uint32_t tx_dropped = 0;        ///< frames the board's queue refused
  uint16_t consecutive_rejects = 0;  ///< rejections since the last accepted frame
};

/// A parameter request waiting for the runner to apply/read it (one at a time).
struct ParamRequest {
  bool pending = false;                      ///< a request is waiting
  bool write = false;                        ///< write (true) or read (false)
  uint8_t param_id = 0;                      ///< raw parameter ID
  float value = 0.0f;                        ///< value to write
};

/// Reads parameter `id` from `config` into `value`; kUnknownParameter if there is none.
protocol::ParamStatus read_parameter(const ControllerConfig& config, const CanInterfaceConfig& can,
                                     uint8_t id, float& value);

/// Writes parameter `id` into `config` / `can` after the protocol's range check. Does not check
/// the mode (the caller does: writes only in a safe mode).
protocol::ParamStatus write_parameter(ControllerConfig& config, CanInterfaceConfig& can, uint8_t id,
                                      float value);

/// Maps the firmware's fault to the protocol's fault code.
protocol::FaultCode to_protocol(Fault fault);

/// Maps a latched fault set to the protocol's FaultBits (bit = code; the e-stop is a state, not a bit).
uint16_t to_protocol_bits(const FaultSet& faults, Mode mode);

/// The CAN adapter of one node.
class CanInterface {
 public:
  explicit CanInterface(const CanInterfaceConfig& config = CanInterfaceConfig{});

  /// Checks one received frame and, if it is an accepted command, writes it into `input`
  /// (command_received, setpoint, mode request). A parameter request is stored for the runner.
  protocol::RxStatus receive(const CanFrame& frame, ControllerInput& input);

  /// Sets the controller-input fields that depend on the adapter's history (comm error, bus-off).
  void finish_input(const CanStatus& bus, ControllerInput& input) const;

  /// The pending parameter request, if any (the runner applies it and calls `answer_param`).
  ParamRequest& param_request() { return param_request_; }
  /// Queues the ParamResponse for the request just handled.
  void answer_param(protocol::ParamStatus status, uint8_t id, float value, bool write);

  /// Encodes the frames due at `tick` into `frames` (at most `capacity`); returns how many.
  uint8_t transmit(const ControllerOutput& out, const CanStatus& bus, uint32_t tick, CanFrame* frames,
                   uint8_t capacity);

  /// Updates the receiver's E2E settings and the grip range from `config`.
  void set_config(const CanInterfaceConfig& config);

  const CanInterfaceConfig& config() const { return config_; }
  const CanInterfaceStats& stats() const { return stats_; }
  CanInterfaceStats& mutable_stats() { return stats_; }
  const protocol::RxCounters& rx_counters() const { return receiver_.counters(); }
  /// Home motor coordinates (MotorPosition reports positions from home).
  void set_home_motor_positions(const MotorArray& home_m) { home_m_ = home_m; }

 private:
  CanInterfaceConfig config_;
  protocol::Receiver receiver_;
  protocol::Transmitter transmitter_;
  CanInterfaceStats stats_;
  ParamRequest param_request_;
  bool response_pending_ = false;
  CanFrame response_frame_;
  MotorArray home_m_{};
  uint32_t heartbeat_ticks_ = 100;
  uint32_t joint_state_ticks_ = 10;
  uint32_t tip_force_ticks_ = 10;
  uint32_t motor_position_ticks_ = 100;
  uint32_t motor_current_ticks_ = 100;
  uint32_t version_ticks_ = 10000;
};

}  // namespace laprob::firmware
