// UDP socket and in-memory pipe transports.

#include "laprob/fri/transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

#include <fmt/format.h>

namespace laprob::fri {

bool parse_ipv4(const std::string& text, std::uint32_t* address) {
  in_addr a{};
  if (inet_pton(AF_INET, text.c_str(), &a) != 1) {
    return false;
  }
  *address = ntohl(a.s_addr);
  return true;
}

std::string to_string(const Endpoint& e) {
  return fmt::format("{}.{}.{}.{}:{}", (e.address >> 24) & 0xffu, (e.address >> 16) & 0xffu,
                     (e.address >> 8) & 0xffu, e.address & 0xffu, e.port);
}

// ---- UDP -----------------------------------------------------------------------------------------

std::unique_ptr<UdpTransport> UdpTransport::open(const UdpConfig& config, std::string* error) {
  std::uint32_t address = 0;
  if (!parse_ipv4(config.bind_address, &address)) {
    if (error != nullptr) {
      *error = fmt::format("not an IPv4 address: '{}'", config.bind_address);
    }
    return nullptr;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    if (error != nullptr) {
      *error = fmt::format("socket: {}", std::strerror(errno));
    }
    return nullptr;
  }
  if (config.receive_buffer_bytes > 0) {
    const int bytes = config.receive_buffer_bytes;
    (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
  }
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(address);
  sa.sin_port = htons(config.bind_port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
    if (error != nullptr) {
      *error = fmt::format("bind {}:{}: {}", config.bind_address, config.bind_port,
                           std::strerror(errno));
    }
    ::close(fd);
    return nullptr;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  const Endpoint local{ntohl(bound.sin_addr.s_addr), ntohs(bound.sin_port)};
  return std::unique_ptr<UdpTransport>(new UdpTransport(fd, local));
}

UdpTransport::~UdpTransport() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

ReceiveStatus UdpTransport::receive(std::uint8_t* buffer, std::size_t capacity, std::size_t* size,
                                    Endpoint* from) {
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  // MSG_TRUNC: the return value is the datagram's real length even when it did not fit.
  const ssize_t n = ::recvfrom(fd_, buffer, capacity, MSG_TRUNC | MSG_DONTWAIT,
                               reinterpret_cast<sockaddr*>(&sa), &len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      return ReceiveStatus::kWouldBlock;
    }
    last_errno_ = errno;
    return ReceiveStatus::kError;
  }
  *size = static_cast<std::size_t>(n);
  if (from != nullptr) {
    *from = Endpoint{ntohl(sa.sin_addr.s_addr), ntohs(sa.sin_port)};
  }
  return ReceiveStatus::kDatagram;
}

SendStatus UdpTransport::send(const std::uint8_t* data, std::size_t size, const Endpoint& to) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(to.address);
  sa.sin_port = htons(to.port);
  const ssize_t n = ::sendto(fd_, data, size, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&sa),
                             sizeof sa);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      return SendStatus::kWouldBlock;
    }
    last_errno_ = errno;
    return SendStatus::kError;
  }
  return SendStatus::kSent;
}

bool wait_readable(int fd, std::int64_t timeout_ns) {
  pollfd p{};
  p.fd = fd;
  p.events = POLLIN;
  timespec ts{};
  timespec* tsp = nullptr;
  if (timeout_ns >= 0) {
    ts.tv_sec = static_cast<time_t>(timeout_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(timeout_ns % 1'000'000'000);
    tsp = &ts;
  }
  while (true) {
    const int r = ::ppoll(&p, 1, tsp, nullptr);
    if (r < 0 && errno == EINTR) {
      continue;
    }
    return r > 0 && (p.revents & POLLIN) != 0;
  }
}

// ---- In-memory pipe ------------------------------------------------------------------------------

class MemoryPipe::Queue {
 public:
  Queue(std::size_t slots, std::size_t slot_bytes)
      : slot_bytes_(slot_bytes), data_(slots * slot_bytes), sizes_(slots, 0) {}

  bool push(const std::uint8_t* data, std::size_t size) {
    if (count_ == sizes_.size()) {
      return false;
    }
    const std::size_t slot = (head_ + count_) % sizes_.size();
    std::memcpy(&data_[slot * slot_bytes_], data, std::min(size, slot_bytes_));
    sizes_[slot] = size;
    ++count_;
    return true;
  }

  bool pop(std::uint8_t* buffer, std::size_t capacity, std::size_t* size) {
    if (count_ == 0) {
      return false;
    }
    const std::size_t stored = std::min(sizes_[head_], slot_bytes_);
    std::memcpy(buffer, &data_[head_ * slot_bytes_], std::min(stored, capacity));
    *size = sizes_[head_];
    head_ = (head_ + 1) % sizes_.size();
    --count_;
    return true;
  }

 private:
  std::size_t slot_bytes_;
  std::vector<std::uint8_t> data_;
  std::vector<std::size_t> sizes_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

class MemoryPipe::End final : public DatagramTransport {
 public:
  End(Queue* in, Queue* out, Endpoint self, Endpoint peer)
      : in_(in), out_(out), self_(self), peer_(peer) {}

  ReceiveStatus receive(std::uint8_t* buffer, std::size_t capacity, std::size_t* size,
                        Endpoint* from) override {
    if (!in_->pop(buffer, capacity, size)) {
      return ReceiveStatus::kWouldBlock;
    }
    if (from != nullptr) {
      *from = peer_;
    }
    return ReceiveStatus::kDatagram;
  }
  SendStatus send(const std::uint8_t* data, std::size_t size, const Endpoint&) override {
    return out_->push(data, size) ? SendStatus::kSent : SendStatus::kWouldBlock;
  }
  int poll_fd() const override { return -1; }
  Endpoint local() const override { return self_; }

 private:
  Queue* in_;
  Queue* out_;
  Endpoint self_;
  Endpoint peer_;
};

MemoryPipe::MemoryPipe(std::size_t slots, std::size_t slot_bytes, Endpoint a_endpoint,
                       Endpoint b_endpoint)
    : a_to_b_(std::make_unique<Queue>(slots, slot_bytes)),
      b_to_a_(std::make_unique<Queue>(slots, slot_bytes)),
      a_(std::make_unique<End>(b_to_a_.get(), a_to_b_.get(), a_endpoint, b_endpoint)),
      b_(std::make_unique<End>(a_to_b_.get(), b_to_a_.get(), b_endpoint, a_endpoint)) {}

MemoryPipe::~MemoryPipe() = default;

DatagramTransport& MemoryPipe::a() noexcept { return *a_; }
DatagramTransport& MemoryPipe::b() noexcept { return *b_; }

}  // namespace laprob::fri
