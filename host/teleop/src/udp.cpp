#include "laprob/teleop/udp.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <utility>

namespace laprob::teleop {
namespace {

sockaddr_in to_sockaddr(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  a.sin_addr.s_addr = htonl(e.address);
  return a;
}

Endpoint from_sockaddr(const sockaddr_in& a) { return Endpoint{ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)}; }

}  // namespace

bool parse_endpoint(const std::string& text, Endpoint& out) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon + 1 >= text.size() || text.size() - colon - 1 > 5) return false;
  in_addr addr{};
  if (inet_pton(AF_INET, text.substr(0, colon).c_str(), &addr) != 1) return false;
  unsigned long port = 0;
  for (std::size_t i = colon + 1; i < text.size(); ++i) {
    if (text[i] < '0' || text[i] > '9') return false;
    port = port * 10 + static_cast<unsigned long>(text[i] - '0');
  }
  if (port > 65535) return false;
  out = Endpoint{ntohl(addr.s_addr), static_cast<std::uint16_t>(port)};
  return true;
}

std::string to_string(const Endpoint& e) {
  return std::to_string((e.address >> 24) & 0xFF) + "." + std::to_string((e.address >> 16) & 0xFF) + "." +
         std::to_string((e.address >> 8) & 0xFF) + "." + std::to_string(e.address & 0xFF) + ":" +
         std::to_string(e.port);
}

UdpSocket::~UdpSocket() { close(); }

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), local_(other.local_), error_(std::move(other.error_)) {}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    local_ = other.local_;
    error_ = std::move(other.error_);
  }
  return *this;
}

bool UdpSocket::open(const Endpoint& local) {
  close();
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error_ = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  const sockaddr_in a = to_sockaddr(local);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    error_ = "bind " + to_string(local) + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    error_ = std::string("getsockname: ") + std::strerror(errno);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  local_ = from_sockaddr(bound);
  error_.clear();
  return true;
}

void UdpSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

NetStatus UdpSocket::receive(std::uint8_t* buffer, std::size_t capacity, std::size_t& size, Endpoint& from) {
  if (fd_ < 0) {
    error_ = "receive: socket closed";
    return NetStatus::kError;
  }
  sockaddr_in a{};
  socklen_t len = sizeof a;
  // MSG_TRUNC: the return value is the datagram's real length, so oversize is detected.
  const ssize_t n = ::recvfrom(fd_, buffer, capacity, MSG_TRUNC, reinterpret_cast<sockaddr*>(&a), &len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return NetStatus::kWouldBlock;
    error_ = std::string("recvfrom: ") + std::strerror(errno);
    return NetStatus::kError;
  }
  size = static_cast<std::size_t>(n);
  from = from_sockaddr(a);
  return NetStatus::kOk;
}

NetStatus UdpSocket::send_to(const std::uint8_t* data, std::size_t size, const Endpoint& to) {
  if (fd_ < 0) {
    error_ = "send: socket closed";
    return NetStatus::kError;
  }
  const sockaddr_in a = to_sockaddr(to);
  const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return NetStatus::kWouldBlock;
    error_ = "sendto " + to_string(to) + ": " + std::strerror(errno);
    return NetStatus::kError;
  }
  return NetStatus::kOk;
}

bool wait_readable(int fd, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    return r > 0 && (p.revents & POLLIN) != 0;
  }
}

}  // namespace laprob::teleop
