#pragma once
/// @file Error events: CAN error message frames (`linux/can/error.h`) and host-side failures, typed.

#include <cstddef>
#include <cstdint>
#include <string>

#include "laprob/can/frame.hpp"

namespace laprob::can {

/// Error classes of an error frame's id (CAN_ERR_* of `linux/can/error.h`), for OpenOptions::error_mask.
namespace err {
inline constexpr std::uint32_t kTxTimeout = 0x001U;  ///< CAN_ERR_TX_TIMEOUT
inline constexpr std::uint32_t kLostArb = 0x002U;    ///< CAN_ERR_LOSTARB, data[0] = bit
inline constexpr std::uint32_t kCrtl = 0x004U;       ///< CAN_ERR_CRTL, data[1] = kCrtl* bits
inline constexpr std::uint32_t kProt = 0x008U;       ///< CAN_ERR_PROT, data[2] = type, data[3] = location
inline constexpr std::uint32_t kTrx = 0x010U;        ///< CAN_ERR_TRX, data[4]
inline constexpr std::uint32_t kAck = 0x020U;        ///< CAN_ERR_ACK
inline constexpr std::uint32_t kBusOff = 0x040U;     ///< CAN_ERR_BUSOFF
inline constexpr std::uint32_t kBusError = 0x080U;   ///< CAN_ERR_BUSERROR (may flood)
inline constexpr std::uint32_t kRestarted = 0x100U;  ///< CAN_ERR_RESTARTED
inline constexpr std::uint32_t kCnt = 0x200U;        ///< CAN_ERR_CNT, data[6] = TEC, data[7] = REC
inline constexpr std::uint32_t kAll = kErrMask;      ///< every class

/// data[1] of a kCrtl error frame.
inline constexpr std::uint8_t kCrtlRxOverflow = 0x01;
inline constexpr std::uint8_t kCrtlTxOverflow = 0x02;
inline constexpr std::uint8_t kCrtlRxWarning = 0x04;
inline constexpr std::uint8_t kCrtlTxWarning = 0x08;
inline constexpr std::uint8_t kCrtlRxPassive = 0x10;
inline constexpr std::uint8_t kCrtlTxPassive = 0x20;
inline constexpr std::uint8_t kCrtlActive = 0x40;
}  // namespace err

/// What happened. Bus-side kinds come from error frames; host-side kinds from the socket.
enum class EventKind : std::uint8_t {
  kTxTimeout,          ///< CAN_ERR_TX_TIMEOUT: the driver gave up sending
  kLostArbitration,    ///< CAN_ERR_LOSTARB; detail = bit position (0 = unknown)
  kControllerProblem,  ///< CAN_ERR_CRTL without a state change; detail = data[1] (overflow bits)
  kErrorWarning,       ///< TEC or REC reached 96; detail = data[1] (kCrtlRx/TxWarning)
  kErrorPassive,       ///< TEC or REC reached 128; detail = data[1] (kCrtlRx/TxPassive)
  kErrorActive,        ///< back to error active; detail = data[1]
  kProtocolViolation,  ///< CAN_ERR_PROT; detail = type (data[2]), location = data[3]
  kTransceiver,        ///< CAN_ERR_TRX; detail = data[4]
  kNoAck,              ///< CAN_ERR_ACK: nobody acknowledged our frame
  kBusOff,             ///< CAN_ERR_BUSOFF: the controller left the bus (go to the safe state)
  kBusError,           ///< CAN_ERR_BUSERROR
  kRestarted,          ///< CAN_ERR_RESTARTED: controller restarted after bus-off
  kRxOverflow,         ///< host: frames were lost before receive() (socket queue full); count = lost
  kInterfaceDown,      ///< host: the interface is down (ENETDOWN)
  kInterfaceGone,      ///< host: the interface was removed (ENODEV)
  kSystemError,        ///< host: another socket error; sys_errno says which
};

/// One error event, with the error counters when the error frame carried them.
struct Event {
  EventKind kind = EventKind::kSystemError;
  std::uint8_t detail = 0;       ///< kind-specific byte (see EventKind)
  std::uint8_t location = 0;     ///< kProtocolViolation: data[3]
  bool has_counters = false;     ///< tx_errors / rx_errors are valid (CAN_ERR_CNT)
  std::uint8_t tx_errors = 0;    ///< TEC (data[6])
  std::uint8_t rx_errors = 0;    ///< REC (data[7])
  int sys_errno = 0;             ///< host-side kinds: errno
  std::uint32_t count = 0;       ///< kRxOverflow: frames lost since the last such event
  std::int64_t timestamp_ns = 0; ///< CLOCK_REALTIME of the error frame or of the failure
};

/// Short stable name of a kind, e.g. "bus-off", "error-passive".
const char* to_string(EventKind kind);
/// One line for logs: kind, details, counters.
std::string describe(const Event& event);

/// Decodes an error frame into events in order of severity-independent class bits (at most
/// kMaxEventsPerErrorFrame); returns how many were written. Non-error frames give 0.
inline constexpr std::size_t kMaxEventsPerErrorFrame = 12;
std::size_t decode_error_frame(const Frame& frame, std::int64_t timestamp_ns,
                               Event (&out)[kMaxEventsPerErrorFrame]);

/// Builds the error frame a controller driver would report (for tests and bus simulation).
Frame make_error_frame(std::uint32_t classes, std::uint8_t crtl = 0, std::uint8_t tx_errors = 0,
                       std::uint8_t rx_errors = 0);

}  // namespace laprob::can
