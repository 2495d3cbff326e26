// "local:<name>": userspace CAN bus, a mesh of Unix SOCK_SEQPACKET connections (see local_bus.hpp).

#include "laprob/can/local_bus.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>

#include "event_queue.hpp"
#include "laprob/can/spec.hpp"
#include "transports.hpp"

namespace laprob::can {

namespace {

using detail::realtime_now_ns;

constexpr int kListenBacklog = 64;
constexpr int kJoinAttempts = 8;

std::atomic<unsigned> g_endpoint_counter{0};

std::string errno_text(int e) { return std::strerror(e); }

bool ends_with(const char* s, std::string_view suffix) {
  const std::size_t n = std::strlen(s);
  return n >= suffix.size() && std::string_view(s + n - suffix.size()) == suffix;
}

std::string base_directory() {
  if (const char* dir = std::getenv("LAPROB_CAN_LOCAL_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  if (const char* run = std::getenv("XDG_RUNTIME_DIR"); run != nullptr && *run != '\0') {
    return std::string(run) + "/laprob-can";
  }
  return fmt::format("/tmp/laprob-can-{}", ::geteuid());
}

// Creates `path` as a private directory (0700) or accepts an existing one that is ours and not a
// symlink: the bus must not be joinable or spoofable by other users.
bool ensure_private_dir(const std::string& path, std::string& error) {
  if (::mkdir(path.c_str(), 0700) != 0 && errno != EEXIST) {
    error = fmt::format("mkdir {}: {}", path, errno_text(errno));
    return false;
  }
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    error = fmt::format("stat {}: {}", path, errno_text(errno));
    return false;
  }
  if (!S_ISDIR(st.st_mode)) {
    error = fmt::format("{} exists and is not a directory", path);
    return false;
  }
  if (st.st_uid != ::geteuid()) {
    error = fmt::format("{} belongs to uid {}, not to us (uid {})", path, st.st_uid, ::geteuid());
    return false;
  }
  return true;
}

bool make_unix_address(const std::string& path, sockaddr_un& addr, std::string& error) {
  addr = sockaddr_un{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path) {
    error = fmt::format("socket path {} is longer than {} bytes; use a shorter bus name or set "
                        "LAPROB_CAN_LOCAL_DIR",
                        path, sizeof addr.sun_path - 1);
    return false;
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return true;
}

void enable_timestamps(int fd) {
  const int on = 1;
  (void)::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
}

// Connects to a peer's listening socket; -1 with errno on failure. The connect itself may wait for
// the peer's accept backlog (bounded by SO_SNDTIMEO), the socket is non-blocking afterwards.
int connect_peer(const std::string& path) {
  sockaddr_un addr{};
  std::string ignored;
  if (!make_unix_address(path, addr, ignored)) {
    errno = ENAMETOOLONG;
    return -1;
  }
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return -1;
  }
  const timeval timeout{1, 0};
  (void)::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  const timeval no_timeout{0, 0};
  (void)::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &no_timeout, sizeof no_timeout);
  (void)::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  enable_timestamps(fd);
  return fd;
}

// Holds flock() on the bus directory: joining and leaving are serialized per bus.
class DirLock {
 public:
  DirLock() = default;
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  ~DirLock() { release(); }

  // Locks `dir`, retrying if a leaving endpoint removed it meanwhile.
  bool acquire(const std::string& dir, std::string& error) {
    for (int attempt = 0; attempt < kJoinAttempts; ++attempt) {
      if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
        error = fmt::format("mkdir {}: {}", dir, errno_text(errno));
        return false;
      }
      fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC | O_NOFOLLOW);
      if (fd_ < 0) {
        if (errno == ENOENT) {
          continue;
        }
        error = fmt::format("open {}: {}", dir, errno_text(errno));
        return false;
      }
      if (::flock(fd_, LOCK_EX) != 0) {
        error = fmt::format("flock {}: {}", dir, errno_text(errno));
        release();
        return false;
      }
      struct stat held {};
      struct stat named {};
      if (::fstat(fd_, &held) == 0 && held.st_nlink > 0 && ::stat(dir.c_str(), &named) == 0 &&
          held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
        if (held.st_uid != ::geteuid()) {
          error = fmt::format("{} belongs to uid {}, not to us", dir, held.st_uid);
          release();
          return false;
        }
        return true;
      }
      release();  // removed by the last endpoint leaving; make it again
    }
    error = fmt::format("could not lock bus directory {}", dir);
    return false;
  }

  // Locks `dir` if it is there (leaving the bus), without making it.
  bool acquire_existing(const std::string& dir) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC | O_NOFOLLOW);
    if (fd_ < 0) {
      return false;
    }
    if (::flock(fd_, LOCK_EX) != 0) {
      release();
      return false;
    }
    return true;
  }

  void release() {
    if (fd_ >= 0) {
      ::close(fd_);  // drops the flock
      fd_ = -1;
    }
  }

 private:
  int fd_ = -1;
};

class LocalBusTransport final : public LocalBusEndpoint {
 public:
  LocalBusTransport(std::string name, std::string dir, const OpenOptions& options)
      : spec_("local:" + name),
        name_(std::move(name)),
        dir_(std::move(dir)),
        fd_enabled_(options.enable_fd),
        loopback_(options.loopback),
        receive_own_(options.receive_own),
        error_mask_(options.error_mask),
        filters_(options.filters ? *options.filters : pass_all_filters()) {}

  ~LocalBusTransport() override {
    DirLock lock;
    const bool locked = lock.acquire_existing(dir_);
    if (listen_fd_ >= 0) {
      ::close(listen_fd_);
      ::unlink(path_.c_str());
    }
    for (int fd : peers_) {
      ::close(fd);
    }
    if (epoll_fd_ >= 0) {
      ::close(epoll_fd_);
    }
    if (locked) {
      ::rmdir(dir_.c_str());  // fails (ENOTEMPTY) while others are on the bus: fine
    }
  }

  // Binds our socket and connects to everyone already on the bus; called with the bus locked.
  bool join(std::string& error) {
    epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
    if (epoll_fd_ < 0) {
      error = fmt::format("{}: epoll_create1: {}", spec_, errno_text(errno));
      return false;
    }
    const unsigned n = g_endpoint_counter.fetch_add(1);
    path_ = fmt::format("{}/{}-{}.sock", dir_, ::getpid(), n);
    sockaddr_un addr{};
    if (!make_unix_address(path_, addr, error)) {
      error = spec_ + ": " + error;
      return false;
    }
    listen_fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0) {
      error = fmt::format("{}: socket(AF_UNIX, SOCK_SEQPACKET): {}", spec_, errno_text(errno));
      return false;
    }
    ::unlink(path_.c_str());  // left by an earlier process with our pid
    if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(listen_fd_, kListenBacklog) != 0) {
      error = fmt::format("{}: bind/listen {}: {}", spec_, path_, errno_text(errno));
      ::close(listen_fd_);
      listen_fd_ = -1;
      return false;
    }
    enable_timestamps(listen_fd_);
    if (!watch(listen_fd_)) {
      error = fmt::format("{}: epoll_ctl: {}", spec_, errno_text(errno));
      return false;
    }

    DIR* d = ::opendir(dir_.c_str());
    if (d == nullptr) {
      error = fmt::format("{}: opendir {}: {}", spec_, dir_, errno_text(errno));
      return false;
    }
    const std::string own = path_.substr(dir_.size() + 1);
    while (const dirent* entry = ::readdir(d)) {
      if (entry->d_name[0] == '.' || !ends_with(entry->d_name, ".sock") || own == entry->d_name) {
        continue;
      }
      const std::string peer_path = dir_ + "/" + entry->d_name;
      const int fd = connect_peer(peer_path);
      if (fd < 0) {
        if (errno == ECONNREFUSED || errno == ENOENT) {
          ::unlink(peer_path.c_str());  // its process is gone; we hold the lock, nobody binds it now
        } else {
          last_error_ = fmt::format("{}: could not connect to {}: {}", spec_, peer_path,
                                    errno_text(errno));
        }
        continue;
      }
      add_peer(fd);
    }
    ::closedir(d);
    return true;
  }

  TxStatus send(const Frame& frame) override {
    if (check_frame(frame) != FrameCheck::kOk) {
      last_error_ = fmt::format("{}: malformed frame (id 0x{:x}, len {})", spec_, frame.id, frame.len);
      return TxStatus::kInvalidFrame;
    }
    if (frame.is_fd() && !fd_enabled_) {
      last_error_ = fmt::format("{}: CAN FD frame on an endpoint without CAN FD", spec_);
      return TxStatus::kInvalidFrame;
    }
    accept_pending();
    Frame wire = frame;
    if (!wire.is_fd()) {
      wire.flags = 0;
      wire.res0 = 0;
    }
    if (loopback_) {
      for (std::size_t i = 0; i < peers_.size();) {
        const ssize_t n = ::send(peers_[i], &wire, wire.wire_size(), MSG_DONTWAIT | MSG_NOSIGNAL);
        if (n < 0 && (errno == EPIPE || errno == ECONNRESET || errno == ENOTCONN)) {
          remove_peer(peers_[i]);
          continue;
        }
        if (n != static_cast<ssize_t>(wire.wire_size())) {
          ++counters_.tx_dropped;  // that peer's queue is full: it misses this frame
          if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
            last_error_ = fmt::format("{}: send to a peer: {}", spec_, errno_text(errno));
          }
        }
        ++i;
      }
      if (receive_own_) {
        own_.push(Received{wire, realtime_now_ns(), {}});
      }
    }
    ++counters_.tx_frames;
    return TxStatus::kSent;
  }

  RxStatus receive(Received& out) override {
    if (events_.pop(out.event)) {
      ++counters_.error_events;
      return RxStatus::kEvent;
    }
    while (own_.pop(out)) {
      if (!frame_passes(filters_, error_mask_, out.frame)) {
        continue;
      }
      if (out.frame.is_error()) {
        push_error_frame(out.frame, out.timestamp_ns);
        if (events_.pop(out.event)) {
          ++counters_.error_events;
          return RxStatus::kEvent;
        }
        continue;
      }
      ++counters_.rx_frames;
      return RxStatus::kFrame;
    }
    for (;;) {
      if (ready_pos_ == ready_count_) {
        const int n = ::epoll_wait(epoll_fd_, ready_.data(), static_cast<int>(ready_.size()), 0);
        if (n <= 0) {
          ready_pos_ = ready_count_ = 0;
          return RxStatus::kWouldBlock;
        }
        ready_count_ = static_cast<std::size_t>(n);
        ready_pos_ = 0;
      }
      const int fd = ready_[ready_pos_++].data.fd;
      if (fd < 0) {
        continue;  // a peer removed during this pass
      }
      if (fd == listen_fd_) {
        accept_pending();
        continue;
      }
      switch (read_peer(fd, out)) {
        case ReadResult::kFrame:
          ++counters_.rx_frames;
          return RxStatus::kFrame;
        case ReadResult::kEvent:
          ++counters_.error_events;
          return RxStatus::kEvent;
        case ReadResult::kNothing:
          break;
      }
    }
  }

  int poll_fd() const override { return epoll_fd_; }

  bool set_filters(const std::vector<Filter>& filters) override {
    filters_ = filters;
    return true;
  }
  bool set_error_mask(std::uint32_t error_mask) override {
    error_mask_ = error_mask & kErrMask;
    return true;
  }
  bool fd_enabled() const override { return fd_enabled_; }
  const std::string& spec() const override { return spec_; }
  const std::string& bus_name() const override { return name_; }
  Counters counters() const override { return counters_; }
  const std::string& last_error() const override { return last_error_; }

  std::size_t peer_count() override {
    accept_pending();
    return peers_.size();
  }
  const std::string& socket_path() const override { return path_; }

 private:
  enum class ReadResult : std::uint8_t { kNothing, kFrame, kEvent };

  // Own frames for receive_own, delivered like the loopback of a raw socket.
  class OwnQueue {
   public:
    void push(const Received& r) {
      if (size_ < ring_.size()) {
        ring_[(head_ + size_++) % ring_.size()] = r;
      }
    }
    bool pop(Received& out) {
      if (size_ == 0) return false;
      out.frame = ring_[head_].frame;
      out.timestamp_ns = ring_[head_].timestamp_ns;
      head_ = (head_ + 1) % ring_.size();
      --size_;
      return true;
    }
   private:
    std::array<Received, 64> ring_{};
    std::size_t head_ = 0;
    std::size_t size_ = 0;
  };

  void push_error_frame(const Frame& frame, std::int64_t timestamp_ns) {
    Event decoded[kMaxEventsPerErrorFrame];
    const std::size_t count = decode_error_frame(frame, timestamp_ns, decoded);
    for (std::size_t i = 0; i < count; ++i) {
      events_.push(decoded[i]);
    }
  }

  bool watch(int fd) {
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.fd = fd;
    return ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, fd, &ev) == 0;
  }

  void add_peer(int fd) {
    if (!watch(fd)) {
      last_error_ = fmt::format("{}: epoll_ctl: {}", spec_, errno_text(errno));
      ::close(fd);
      return;
    }
    peers_.push_back(fd);
  }

  void remove_peer(int fd) {
    const auto it = std::find(peers_.begin(), peers_.end(), fd);
    if (it == peers_.end()) {
      return;
    }
    peers_.erase(it);
    ::epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
    ::close(fd);
    for (std::size_t i = ready_pos_; i < ready_count_; ++i) {
      if (ready_[i].data.fd == fd) {
        ready_[i].data.fd = -1;
      }
    }
  }

  void accept_pending() {
    for (;;) {
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) {
        return;  // EAGAIN, or a failure a later call retries
      }
      enable_timestamps(fd);
      add_peer(fd);
    }
  }

  // Reads one message from a peer and turns it into a frame, an event, or nothing.
  ReadResult read_peer(int fd, Received& out) {
    Frame frame;
    iovec iov{&frame, sizeof frame};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + 64];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        remove_peer(fd);
      }
      return ReadResult::kNothing;
    }
    if (n == 0) {
      // End of stream, or a zero-length message from a misbehaving peer.
      pollfd p{fd, POLLRDHUP, 0};
      if (::poll(&p, 1, 0) == 1 && (p.revents & (POLLRDHUP | POLLHUP)) != 0) {
        remove_peer(fd);
      } else {
        ++counters_.rx_malformed;
        ++counters_.rx_dropped;
      }
      return ReadResult::kNothing;
    }
    const bool truncated = (msg.msg_flags & MSG_TRUNC) != 0;
    const bool classic = n == static_cast<ssize_t>(kClassicMtu);
    const bool fd_size = n == static_cast<ssize_t>(kFdMtu);
    if (truncated || (!classic && !fd_size)) {
      ++counters_.rx_malformed;
      ++counters_.rx_dropped;
      return ReadResult::kNothing;
    }
    if (classic) {
      frame.flags = 0;
      frame.res0 = 0;
    } else {
      frame.flags |= kFdFdf;
    }
    if (check_frame(frame) != FrameCheck::kOk || (classic && frame.is_fd())) {
      ++counters_.rx_malformed;
      ++counters_.rx_dropped;
      return ReadResult::kNothing;
    }
    if (frame.is_fd() && !fd_enabled_) {
      return ReadResult::kNothing;  // as a raw socket without CAN_RAW_FD_FRAMES: not for us
    }
    if (!frame_passes(filters_, error_mask_, frame)) {
      return ReadResult::kNothing;
    }
    std::int64_t timestamp_ns = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        timestamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
      }
    }
    if (timestamp_ns == 0) {
      timestamp_ns = realtime_now_ns();
    }
    if (frame.is_error()) {
      push_error_frame(frame, timestamp_ns);
      return events_.pop(out.event) ? ReadResult::kEvent : ReadResult::kNothing;
    }
    out.frame = frame;
    out.timestamp_ns = timestamp_ns;
    return ReadResult::kFrame;
  }

  std::string spec_;
  std::string name_;
  std::string dir_;
  std::string path_;
  bool fd_enabled_;
  bool loopback_;
  bool receive_own_;
  std::uint32_t error_mask_;
  std::vector<Filter> filters_;
  int listen_fd_ = -1;
  int epoll_fd_ = -1;
  std::vector<int> peers_;
  std::array<epoll_event, 16> ready_{};
  std::size_t ready_count_ = 0;
  std::size_t ready_pos_ = 0;
  Counters counters_{};
  std::string last_error_;
  detail::EventQueue events_;
  OwnQueue own_;
};

}  // namespace

std::string local_bus_directory(std::string_view name) {
  return base_directory() + "/" + std::string(name);
}

LocalOpenResult open_local(std::string_view name, const OpenOptions& options) {
  LocalOpenResult result;
  const SpecResult parsed = parse_spec("local:" + std::string(name));
  if (!parsed.spec) {
    result.error = parsed.error;
    return result;
  }
  const std::string spec = "local:" + std::string(name);
  const std::string base = base_directory();
  std::string error;
  if (!ensure_private_dir(base, error)) {
    result.error = spec + ": " + error;
    return result;
  }
  const std::string dir = local_bus_directory(name);
  DirLock lock;
  if (!lock.acquire(dir, error)) {
    result.error = spec + ": " + error;
    return result;
  }
  auto endpoint = std::make_unique<LocalBusTransport>(std::string(name), dir, options);
  if (!endpoint->join(error)) {
    lock.release();
    result.error = error;
    return result;  // the endpoint's destructor undoes the partial join
  }
  result.endpoint = std::move(endpoint);
  return result;
}

}  // namespace laprob::can
