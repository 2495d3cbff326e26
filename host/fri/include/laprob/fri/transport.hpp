#pragma once
/// @file
/// Datagram transports for the FRI link: one non-blocking interface, a UDP socket (IPv4) and an
/// in-memory pipe for deterministic lockstep tests. No call blocks; wait on poll_fd().

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace laprob::fri {

/// An IPv4 address and port, host byte order.
struct Endpoint {
  std::uint32_t address = 0;  ///< e.g. 0x7f000001 for 127.0.0.1
  std::uint16_t port = 0;     ///< UDP port
  /// A usable destination (port set).
  bool valid() const noexcept { return port != 0; }
};
/// Component-wise equality.
inline bool operator==(const Endpoint& a, const Endpoint& b) {
  return a.address == b.address && a.port == b.port;
}
/// Negation of operator==.
inline bool operator!=(const Endpoint& a, const Endpoint& b) { return !(a == b); }

/// 127.0.0.1 in host byte order.
inline constexpr std::uint32_t kLoopbackAddress = 0x7f000001u;

/// Parses a dotted IPv4 address ("127.0.0.1"); false when it is not one.
bool parse_ipv4(const std::string& text, std::uint32_t* address);
/// Formats an endpoint as "a.b.c.d:port".
std::string to_string(const Endpoint& endpoint);

/// Result of DatagramTransport::receive().
enum class ReceiveStatus : std::uint8_t {
  kDatagram,    ///< one datagram; its full size (possibly above the capacity) in *size
  kWouldBlock,  ///< nothing pending
  kError,       ///< a socket error (counted; the transport stays usable)
};

/// Result of DatagramTransport::send().
enum class SendStatus : std::uint8_t {
  kSent,        ///< handed to the network / pipe
  kWouldBlock,  ///< queue full, nothing sent
  kError,       ///< not sent
};

/// One datagram endpoint.
class DatagramTransport {
 public:
  virtual ~DatagramTransport() = default;
  /// Receives one pending datagram into [buffer, buffer + capacity). *size is the datagram's real
  /// size; when it exceeds capacity only capacity bytes were stored (the caller sees it oversized).
  virtual ReceiveStatus receive(std::uint8_t* buffer, std::size_t capacity, std::size_t* size,
                                Endpoint* from) = 0;
  /// Sends one datagram to `to`.
  virtual SendStatus send(const std::uint8_t* data, std::size_t size, const Endpoint& to) = 0;
  /// File descriptor that becomes readable when a datagram is pending; -1 if there is none (the
  /// in-memory pipe: poll it by calling receive()).
  virtual int poll_fd() const = 0;
  /// Local address of this endpoint.
  virtual Endpoint local() const = 0;
};

/// Where a UDP transport binds.
struct UdpConfig {
  std::string bind_address = "127.0.0.1";  ///< dotted IPv4; "0.0.0.0" for all interfaces
  std::uint16_t bind_port = 30200;         ///< 0: an ephemeral port (see local())
  int receive_buffer_bytes = 0;            ///< SO_RCVBUF; 0 = system default
};

/// A non-blocking IPv4 UDP socket.
class UdpTransport final : public DatagramTransport {
 public:
  /// Opens and binds; nullptr with a reason in *error on failure.
  static std::unique_ptr<UdpTransport> open(const UdpConfig& config, std::string* error);
  ~UdpTransport() override;
  UdpTransport(const UdpTransport&) = delete;
  UdpTransport& operator=(const UdpTransport&) = delete;

  ReceiveStatus receive(std::uint8_t* buffer, std::size_t capacity, std::size_t* size,
                        Endpoint* from) override;
  SendStatus send(const std::uint8_t* data, std::size_t size, const Endpoint& to) override;
  int poll_fd() const override { return fd_; }
  Endpoint local() const override { return local_; }
  /// errno of the last kError, 0 if none.
  int last_errno() const noexcept { return last_errno_; }

 private:
  UdpTransport(int fd, Endpoint local) : fd_(fd), local_(local) {}
  int fd_;
  Endpoint local_;
  int last_errno_ = 0;
};

/// Waits until `fd` is readable or `timeout_ns` passed (-1: forever); true when readable.
bool wait_readable(int fd, std::int64_t timeout_ns);

/// Two connected in-memory endpoints (a and b), each direction a ring of fixed-size slots
/// allocated once. Single-threaded. Each end reports the other's endpoint as the sender.
class MemoryPipe {
 public:
  /// `slots` datagrams per direction, each up to `slot_bytes` (larger ones are stored cut, with
  /// their real size, so tests can deliver oversized datagrams).
  explicit MemoryPipe(std::size_t slots = 64, std::size_t slot_bytes = 2048,
                      Endpoint a_endpoint = {kLoopbackAddress, 30200},
                      Endpoint b_endpoint = {kLoopbackAddress, 30201});
  ~MemoryPipe();
  MemoryPipe(const MemoryPipe&) = delete;
  MemoryPipe& operator=(const MemoryPipe&) = delete;

  /// End a (by convention the client's).
  DatagramTransport& a() noexcept;
  /// End b (by convention the robot's).
  DatagramTransport& b() noexcept;

 private:
  class Queue;
  class End;
  std::unique_ptr<Queue> a_to_b_;
  std::unique_ptr<Queue> b_to_a_;
  std::unique_ptr<End> a_;
  std::unique_ptr<End> b_;
};

}  // namespace laprob::fri
