#pragma once
/// @file The CAN transport interface: one non-blocking endpoint on one bus, opened by a spec string.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "laprob/can/event.hpp"
#include "laprob/can/filter.hpp"
#include "laprob/can/frame.hpp"

namespace laprob::can {

/// Result of Transport::send().
enum class TxStatus : std::uint8_t {
  kSent,          ///< handed to the bus (counters.tx_frames)
  kWouldBlock,    ///< transmit queue full, nothing sent; try again next cycle (counters.tx_dropped)
  kInvalidFrame,  ///< check_frame() failed, or an FD frame on a classic-only endpoint
  kError,         ///< not sent; an Event saying why is queued for receive() (counters.tx_dropped)
};

/// Result of Transport::receive().
enum class RxStatus : std::uint8_t {
  kFrame,       ///< Received::frame and timestamp_ns are valid
  kWouldBlock,  ///< nothing pending: wait on poll_fd()
  kEvent,       ///< Received::event is valid (an error frame or a socket failure)
};

/// What receive() hands back.
struct Received {
  Frame frame;                   ///< kFrame: the frame (FD frames carry kFdFdf)
  std::int64_t timestamp_ns = 0; ///< kFrame: CLOCK_REALTIME when the frame reached the host's stack
  Event event;                   ///< kEvent: the event
};

/// Monotonic counters of one endpoint since open.
struct Counters {
  std::uint64_t tx_frames = 0;     ///< frames send() handed on
  std::uint64_t tx_dropped = 0;    ///< frames send() did not hand on (kWouldBlock, kError); local: per peer
  std::uint64_t rx_frames = 0;     ///< frames receive() returned
  std::uint64_t rx_dropped = 0;    ///< frames lost before receive(): queue overflow, malformed messages
  std::uint64_t rx_malformed = 0;  ///< of rx_dropped: messages that were not a well-formed frame
  std::uint64_t error_events = 0;  ///< events receive() returned
};

/// How to open an endpoint. Defaults follow a SocketCAN raw socket, except that error frames are on.
struct OpenOptions {
  bool enable_fd = true;                ///< use CAN FD if the bus allows it (CAN_RAW_FD_FRAMES)
  bool loopback = true;                 ///< other endpoints on this host see our frames (CAN_RAW_LOOPBACK)
  bool receive_own = false;             ///< we see our own frames too (CAN_RAW_RECV_OWN_MSGS)
  std::uint32_t error_mask = err::kAll; ///< error classes delivered as events (CAN_RAW_ERR_FILTER)
  std::optional<std::vector<Filter>> filters;  ///< receive filters; unset = pass all
  int rx_buffer_bytes = 0;              ///< socket receive buffer (SO_RCVBUF); 0 = system default
};

/// One endpoint on a CAN bus. Non-blocking throughout: no call waits, so it can run in a 1 kHz
/// loop; wait for input with poll()/epoll on poll_fd(). Not thread-safe; use from one thread.
class Transport {
 public:
  virtual ~Transport() = default;
  Transport() = default;
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  /// Sends one frame without blocking.
  virtual TxStatus send(const Frame& frame) = 0;
  /// Returns the next pending event, else the next frame passing the filters, else kWouldBlock.
  /// Drain it (call until kWouldBlock) each cycle: events queued by send() do not wake poll_fd().
  virtual RxStatus receive(Received& out) = 0;
  /// A descriptor that polls readable when receive() may have something (POLLIN).
  virtual int poll_fd() const = 0;
  /// Replaces the receive filters (CAN_RAW_FILTER semantics; empty = receive no data frames).
  virtual bool set_filters(const std::vector<Filter>& filters) = 0;
  /// Replaces the error classes delivered as events.
  virtual bool set_error_mask(std::uint32_t error_mask) = 0;
  /// True if this endpoint sends and receives CAN FD frames.
  virtual bool fd_enabled() const = 0;
  /// The spec this endpoint was opened with, e.g. "socketcan:vcan0".
  virtual const std::string& spec() const = 0;
  /// The bus name without the transport prefix ("vcan0", "bus0"), as candump prints it.
  virtual const std::string& bus_name() const = 0;
  /// Counters since open.
  virtual Counters counters() const = 0;
  /// Text of the most recent failure (set_filters, send, receive), empty if none.
  virtual const std::string& last_error() const = 0;
};

/// open()'s result: a transport, or why there is none.
struct OpenResult {
  std::unique_ptr<Transport> transport;
  std::string error;
  explicit operator bool() const { return transport != nullptr; }
};

/// Opens `spec` (see spec.hpp: "socketcan:<ifname>" or "local:<name>"). Never throws.
OpenResult open(std::string_view spec, const OpenOptions& options = {});

/// The forms open() accepts, for usage texts.
inline constexpr const char* kSpecHelp =
    "socketcan:<ifname> (Linux SocketCAN raw socket, e.g. socketcan:vcan0) or "
    "local:<name> (userspace bus shared by processes on this machine, e.g. local:bus0)";

}  // namespace laprob::can
