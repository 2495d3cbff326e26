#pragma once
/// The hardware seam: everything the core asks of a board, as plain structs plus a small
/// compile-time interface (the `Board` concept used by `FirmwareRunner<Board>`).

#include <array>
#include <cstdint>

#include "laprob/firmware/types.hpp"
#include "laprob/protocol/can_frame.hpp"

namespace laprob::firmware {

/// Raw sensor sample taken at the start of a tick.
struct SenseSample {
  std::array<int32_t, kMotorCount> encoder_counts{};  ///< incremental counts since power-up
  MotorArray current_A{};        ///< phase/coil current from the ADC, per motor
  bool encoder_valid = true;     ///< the encoder interface reports no error (signal, CRC, ...)
  bool adc_valid = true;         ///< the ADC conversion completed in time
  bool estop_input = false;      ///< the hardware e-stop line is asserted
};

/// Drive output written at the end of a tick.
struct DriveCommand {
  MotorArray current_A{};  ///< current command per motor (the drive's current loop follows it)
  bool enable = false;     ///< bridge enable; false = all bridges off (safe state)
};

/// A classic CAN 2.0 frame as the board's CAN peripheral sees it (raw id, dlc, 8 data bytes).
/// It is the protocol's frame type, so no copy sits between the driver and the decoder.
using CanFrame = protocol::CanFrame;

/// Error state of the CAN controller (TEC/REC classes of linux/can/error.h).
enum class CanBusState : uint8_t {
  kActive = 0,   ///< TEC/REC 0..95
  kWarning = 1,  ///< 96..127
  kPassive = 2,  ///< 128..255
  kBusOff = 3,   ///< TEC >= 256: the node is off the bus
};

/// The CAN controller's status as the board reads it.
struct CanStatus {
  CanBusState state = CanBusState::kActive;  ///< error state
  uint8_t tec = 0;                           ///< transmit error counter, saturated at 255
  uint8_t rec = 0;                           ///< receive error counter, saturated at 255
};

/// The board interface, checked at compile time by `FirmwareRunner<Board>`. A board provides:
///
///     void read_sense(SenseSample& out);           // encoders + ADC + e-stop, this tick
///     void write_drive(const DriveCommand& cmd);   // current commands + enable
///     uint32_t now_us();                           // free-running microsecond clock
///     bool can_receive(CanFrame& out);             // pop one received frame, false if none
///     bool can_send(const CanFrame& frame);        // queue one frame, false if the queue is full
///     CanStatus can_status();                      // controller error state and counters
///
/// The port calls `FirmwareRunner::tick()` at the fast rate (10 kHz). Nothing else crosses the seam.

}  // namespace laprob::firmware
