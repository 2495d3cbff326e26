// "socketcan:<ifname>": a CAN_RAW socket on a Linux CAN interface.

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <ctime>
#include <optional>

#include <fmt/format.h>

#include "event_queue.hpp"
#include "laprob/can/transport.hpp"
#include "transports.hpp"

namespace laprob::can::detail {

// The public types are the kernel's, byte for byte.
static_assert(sizeof(struct can_frame) == kClassicMtu && sizeof(struct canfd_frame) == kFdMtu);
static_assert(CAN_MTU == kClassicMtu && CANFD_MTU == kFdMtu);
static_assert(offsetof(struct canfd_frame, data) == offsetof(Frame, data));
static_assert(offsetof(struct canfd_frame, flags) == offsetof(Frame, flags));
static_assert(offsetof(struct can_frame, len8_dlc) == offsetof(Frame, len8_dlc));
static_assert(CAN_EFF_FLAG == kEffFlag && CAN_RTR_FLAG == kRtrFlag && CAN_ERR_FLAG == kErrFlag);
static_assert(CAN_SFF_MASK == kSffMask && CAN_EFF_MASK == kEffMask && CAN_ERR_MASK == kErrMask);
static_assert(CANFD_BRS == kFdBrs && CANFD_ESI == kFdEsi && CANFD_FDF == kFdFdf);
static_assert(CAN_INV_FILTER == kInvFilter && sizeof(struct can_filter) == sizeof(Filter));
static_assert(CAN_ERR_TX_TIMEOUT == err::kTxTimeout && CAN_ERR_LOSTARB == err::kLostArb &&
              CAN_ERR_CRTL == err::kCrtl && CAN_ERR_PROT == err::kProt && CAN_ERR_TRX == err::kTrx &&
              CAN_ERR_ACK == err::kAck && CAN_ERR_BUSOFF == err::kBusOff &&
              CAN_ERR_BUSERROR == err::kBusError && CAN_ERR_RESTARTED == err::kRestarted &&
              CAN_ERR_CNT == err::kCnt);
static_assert(CAN_ERR_CRTL_RX_OVERFLOW == err::kCrtlRxOverflow &&
              CAN_ERR_CRTL_TX_OVERFLOW == err::kCrtlTxOverflow &&
              CAN_ERR_CRTL_RX_WARNING == err::kCrtlRxWarning &&
              CAN_ERR_CRTL_TX_WARNING == err::kCrtlTxWarning &&
              CAN_ERR_CRTL_RX_PASSIVE == err::kCrtlRxPassive &&
              CAN_ERR_CRTL_TX_PASSIVE == err::kCrtlTxPassive && CAN_ERR_CRTL_ACTIVE == err::kCrtlActive);

std::int64_t realtime_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

namespace {

Event host_event(int sys_errno) {
  Event event;
  switch (sys_errno) {
    case ENETDOWN: event.kind = EventKind::kInterfaceDown; break;
    case ENODEV:
    case ENXIO: event.kind = EventKind::kInterfaceGone; break;
    default: event.kind = EventKind::kSystemError; break;
  }
  event.sys_errno = sys_errno;
  event.timestamp_ns = realtime_now_ns();
  return event;
}

class SocketCanTransport final : public Transport {
 public:
  SocketCanTransport(int fd, std::string ifname, bool fd_enabled)
      : fd_(fd), spec_("socketcan:" + ifname), ifname_(std::move(ifname)), fd_enabled_(fd_enabled) {}
  ~SocketCanTransport() override { ::close(fd_); }

  TxStatus send(const Frame& frame) override {
    if (check_frame(frame) != FrameCheck::kOk) {
      last_error_ = fmt::format("{}: malformed frame (id 0x{:x}, len {})", spec_, frame.id, frame.len);
      return TxStatus::kInvalidFrame;
    }
    ssize_t n = 0;
    std::size_t size = 0;
    if (frame.is_fd()) {
      if (!fd_enabled_) {
        last_error_ = fmt::format("{}: CAN FD frame on an endpoint without CAN FD", spec_);
        return TxStatus::kInvalidFrame;
      }
      canfd_frame out{};
      std::memcpy(&out, &frame, sizeof out);
      size = sizeof out;
      n = ::send(fd_, &out, size, MSG_DONTWAIT);
    } else {
      can_frame out{};
      out.can_id = frame.id;
      out.len = frame.len;
      out.len8_dlc = frame.len8_dlc;
      std::memcpy(out.data, frame.data, sizeof out.data);
      size = sizeof out;
      n = ::send(fd_, &out, size, MSG_DONTWAIT);
    }
    if (n == static_cast<ssize_t>(size)) {
      ++counters_.tx_frames;
      return TxStatus::kSent;
    }
    ++counters_.tx_dropped;
    const int e = n < 0 ? errno : EIO;
    if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) {
      last_error_ = fmt::format("{}: transmit queue full", spec_);
      return TxStatus::kWouldBlock;
    }
    last_error_ = fmt::format("{}: send failed: {}", spec_, std::strerror(e));
    events_.push(host_event(e));
    return TxStatus::kError;
  }

  RxStatus receive(Received& out) override {
    if (events_.pop(out.event)) {
      ++counters_.error_events;
      return RxStatus::kEvent;
    }
    if (stash_) {
      out.frame = stash_->frame;
      out.timestamp_ns = stash_->timestamp_ns;
      stash_.reset();
      ++counters_.rx_frames;
      return RxStatus::kFrame;
    }
    for (;;) {
      Frame frame;
      iovec iov{&frame, sizeof frame};
      alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64];
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      if (n < 0) {
        const int e = errno;
        if (e == EAGAIN || e == EWOULDBLOCK) {
          return RxStatus::kWouldBlock;
        }
        if (e == EINTR) {
          continue;
        }
        last_error_ = fmt::format("{}: receive failed: {}", spec_, std::strerror(e));
        out.event = host_event(e);
        ++counters_.error_events;
        return RxStatus::kEvent;
      }
      std::int64_t timestamp_ns = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) {
          continue;
        }
        if (c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          timestamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t dropped = 0;
          std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
          note_overflow(dropped);
        }
      }
      if (timestamp_ns == 0) {
        timestamp_ns = realtime_now_ns();
      }
      if (n == static_cast<ssize_t>(kClassicMtu)) {
        frame.flags = 0;  // can_frame's padding byte
        frame.res0 = 0;
        if (frame.len > kClassicMaxLen) {
          frame.len = kClassicMaxLen;
        }
      } else if (n == static_cast<ssize_t>(kFdMtu)) {
        frame.flags |= kFdFdf;
        if (frame.len > kFdMaxLen) {
          frame.len = kFdMaxLen;
        }
      } else {
        ++counters_.rx_malformed;
        ++counters_.rx_dropped;
        continue;
      }
      if (frame.is_error()) {
        Event decoded[kMaxEventsPerErrorFrame];
        const std::size_t count = decode_error_frame(frame, timestamp_ns, decoded);
        for (std::size_t i = 0; i < count; ++i) {
          events_.push(decoded[i]);
        }
        if (events_.pop(out.event)) {
          ++counters_.error_events;
          return RxStatus::kEvent;
        }
        continue;
      }
      if (events_.pop(out.event)) {  // an overflow event goes before the frame that revealed it
        stash_ = Received{frame, timestamp_ns, {}};
        ++counters_.error_events;
        return RxStatus::kEvent;
      }
      out.frame = frame;
      out.timestamp_ns = timestamp_ns;
      ++counters_.rx_frames;
      return RxStatus::kFrame;
    }
  }

  int poll_fd() const override { return fd_; }

  bool set_filters(const std::vector<Filter>& filters) override {
    const void* data = filters.empty() ? nullptr : filters.data();
    const auto size = static_cast<socklen_t>(filters.size() * sizeof(Filter));
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, data, size) != 0) {
      last_error_ = fmt::format("{}: CAN_RAW_FILTER: {}", spec_, std::strerror(errno));
      return false;
    }
    return true;
  }

  bool set_error_mask(std::uint32_t error_mask) override {
    const can_err_mask_t mask = error_mask & CAN_ERR_MASK;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0) {
      last_error_ = fmt::format("{}: CAN_RAW_ERR_FILTER: {}", spec_, std::strerror(errno));
      return false;
    }
    return true;
  }

  bool fd_enabled() const override { return fd_enabled_; }
  const std::string& spec() const override { return spec_; }
  const std::string& bus_name() const override { return ifname_; }
  Counters counters() const override { return counters_; }
  const std::string& last_error() const override { return last_error_; }

  void push_event(const Event& event) { events_.push(event); }

 private:
  // SO_RXQ_OVFL reports the socket's drop count since open; an increase means lost frames.
  void note_overflow(std::uint32_t dropped_total) {
    if (dropped_total != last_rxq_dropped_) {
      const std::uint32_t lost = dropped_total - last_rxq_dropped_;
      last_rxq_dropped_ = dropped_total;
      counters_.rx_dropped += lost;
      Event event;
      event.kind = EventKind::kRxOverflow;
      event.count = lost;
      event.timestamp_ns = realtime_now_ns();
      events_.push(event);
    }
  }

  int fd_;
  std::string spec_;
  std::string ifname_;
  bool fd_enabled_;
  Counters counters_{};
  std::string last_error_;
  EventQueue events_;
  std::optional<Received> stash_;
  std::uint32_t last_rxq_dropped_ = 0;
};

bool set_int_option(int fd, int level, int name, int value) {
  return ::setsockopt(fd, level, name, &value, sizeof value) == 0;
}

}  // namespace

std::unique_ptr<Transport> open_socketcan(const std::string& ifname, const OpenOptions& options,
                                          std::string& error) {
  const std::string spec = "socketcan:" + ifname;
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
      error = fmt::format(
          "{}: this kernel has no CAN support (socket(AF_CAN, SOCK_RAW, CAN_RAW): {}); use "
          "local:<name> or run inside the UML HIL rig (hil/uml/run-in-uml)",
          spec, std::strerror(e));
    } else {
      error = fmt::format("{}: socket(AF_CAN): {}", spec, std::strerror(e));
    }
    return nullptr;
  }
  auto fail = [&](std::string message) -> std::unique_ptr<Transport> {
    ::close(fd);
    error = std::move(message);
    return nullptr;
  };

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname.data(), std::min(ifname.size(), sizeof ifr.ifr_name - 1));
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    const int e = errno;
    if (e == ENODEV) {
      return fail(fmt::format("{}: no network interface '{}' (create one: ip link add dev {} type "
                              "vcan && ip link set {} up)",
                              spec, ifname, ifname, ifname));
    }
    return fail(fmt::format("{}: SIOCGIFINDEX: {}", spec, std::strerror(e)));
  }
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(fd, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    return fail(fmt::format("{}: '{}' is not a CAN interface", spec, ifname));
  }
  int mtu = 0;
  if (::ioctl(fd, SIOCGIFMTU, &ifr) == 0) {
    mtu = ifr.ifr_mtu;
  }
  const bool fd_enabled = options.enable_fd && mtu >= static_cast<int>(CANFD_MTU);
  bool up = true;
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0) {
    up = (ifr.ifr_flags & IFF_UP) != 0;
  }

  if (fd_enabled && !set_int_option(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, 1)) {
    return fail(fmt::format("{}: CAN_RAW_FD_FRAMES: {}", spec, std::strerror(errno)));
  }
  if (!set_int_option(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, options.loopback ? 1 : 0) ||
      !set_int_option(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, options.receive_own ? 1 : 0)) {
    return fail(fmt::format("{}: CAN_RAW_LOOPBACK/RECV_OWN_MSGS: {}", spec, std::strerror(errno)));
  }
  if (!set_int_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1) ||
      !set_int_option(fd, SOL_SOCKET, SO_RXQ_OVFL, 1)) {
    return fail(fmt::format("{}: SO_TIMESTAMPNS/SO_RXQ_OVFL: {}", spec, std::strerror(errno)));
  }
  if (options.rx_buffer_bytes > 0 &&
      !set_int_option(fd, SOL_SOCKET, SO_RCVBUF, options.rx_buffer_bytes)) {
    return fail(fmt::format("{}: SO_RCVBUF: {}", spec, std::strerror(errno)));
  }
  auto transport = std::make_unique<SocketCanTransport>(fd, ifname, fd_enabled);
  if (!transport->set_error_mask(options.error_mask) ||
      (options.filters && !transport->set_filters(*options.filters))) {
    error = transport->last_error();
    return nullptr;  // the transport closes fd
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    error = fmt::format("{}: bind: {}", spec, std::strerror(errno));
    return nullptr;
  }
  if (!up) {
    Event event;
    event.kind = EventKind::kInterfaceDown;
    event.sys_errno = ENETDOWN;
    event.timestamp_ns = realtime_now_ns();
    transport->push_event(event);
  }
  return transport;
}

}  // namespace laprob::can::detail
