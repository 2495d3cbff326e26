#pragma once
/// @file "local:<name>": a userspace CAN bus for machines whose kernel has no CAN.
///
/// Design (hub-less mesh of Unix SOCK_SEQPACKET connections, nothing leaves the machine):
/// - The bus is a directory, local_bus_directory(name), mode 0700. Each endpoint binds a listening
///   SOCK_SEQPACKET socket `<dir>/<pid>-<n>.sock` and connects to every endpoint already there.
///   Joining (bind, scan, connect) happens under flock() on the directory, so every pair of endpoints
///   is connected exactly once: a joiner sees all earlier endpoints, earlier ones accept the joiner.
/// - A frame is one message of 16 (classic) or 72 (FD) bytes, `struct can_frame`/`canfd_frame`,
///   written to every peer connection. Receive timestamps are the kernel's (SO_TIMESTAMPNS).
/// - Semantics as a SocketCAN raw socket on a vcan: own frames are not echoed unless receive_own;
///   other endpoints get them (loopback on); filters and error masks behave like CAN_RAW; FD frames
///   are not delivered to endpoints opened without FD. An error frame sent on the bus (tests, bus
///   simulation) reaches the others as events, the way a controller's error frames would.
/// - A peer whose queue is full misses that frame (tx_dropped, counted per peer); a peer that exits
///   is dropped from the mesh; a socket file left by a crashed process is removed by the next joiner.
///   Messages that are not a frame (wrong size, bad len) are counted (rx_malformed) and dropped.
/// - Frames from one peer arrive in order; frames from different peers are not globally ordered.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "laprob/can/transport.hpp"

namespace laprob::can {

/// Directory of local bus `name`: under $LAPROB_CAN_LOCAL_DIR if set, else $XDG_RUNTIME_DIR/laprob-can,
/// else /tmp/laprob-can-<uid>.
std::string local_bus_directory(std::string_view name);

/// A local bus endpoint, with what only this transport can tell.
class LocalBusEndpoint : public Transport {
 public:
  /// Endpoints currently connected to this one (accepts pending joiners first).
  virtual std::size_t peer_count() = 0;
  /// Path of this endpoint's listening socket.
  virtual const std::string& socket_path() const = 0;
};

/// Result of open_local().
struct LocalOpenResult {
  std::unique_ptr<LocalBusEndpoint> endpoint;
  std::string error;
};

/// Joins local bus `name` (validated as in parse_spec). open("local:<name>") calls this.
LocalOpenResult open_local(std::string_view name, const OpenOptions& options = {});

}  // namespace laprob::can
