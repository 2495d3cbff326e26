// What only the local: bus has: its directory, peers joining and leaving, other processes, and
// garbage on its sockets.

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>

#include <gtest/gtest.h>

#include "bus_test_support.hpp"
#include "laprob/can/local_bus.hpp"

namespace laprob::can::test {
namespace {

std::string bus_name() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info->name();
  if (name.size() > 40) name.resize(40);
  return "lb-" + std::to_string(::getpid()) + "-" + name;
}

std::unique_ptr<LocalBusEndpoint> join(const std::string& name, const OpenOptions& options = {}) {
  LocalOpenResult r = open_local(name, options);
  EXPECT_TRUE(r.endpoint != nullptr) << r.error;
  return std::move(r.endpoint);
}

// A raw client on an endpoint's socket, as a buggy or hostile process would be.
int raw_connect(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

TEST(LocalBus, DirectoryIsPrivateAndGoesWithTheLastEndpoint) {
  const std::string name = bus_name();
  const std::string dir = local_bus_directory(name);
  {
    auto a = join(name);
    auto b = join(name);
    ASSERT_TRUE(a && b);
    struct stat st {};
    ASSERT_EQ(::stat(dir.c_str(), &st), 0);
    EXPECT_TRUE(S_ISDIR(st.st_mode));
    EXPECT_EQ(st.st_mode & 0077, 0U);
    EXPECT_EQ(a->socket_path().rfind(dir + "/", 0), 0U) << a->socket_path();
    EXPECT_EQ(::access(a->socket_path().c_str(), F_OK), 0);
  }
  EXPECT_NE(::access(dir.c_str(), F_OK), 0);
}

TEST(LocalBus, EveryParticipantGetsEveryOtherParticipantsFrames) {
  constexpr int kN = 6;
  const std::string name = bus_name();
  std::vector<std::unique_ptr<LocalBusEndpoint>> eps;
  for (int k = 0; k < kN; ++k) {
    eps.push_back(join(name));
    ASSERT_TRUE(eps.back());
  }
  for (int k = 0; k < kN; ++k) {
    ASSERT_EQ(eps[k]->send(Frame::classic(0x100 + static_cast<std::uint32_t>(k), {})), TxStatus::kSent);
  }
  for (int k = 0; k < kN; ++k) {
    std::vector<bool> seen(kN, false);
    for (int m = 0; m < kN - 1; ++m) {
      Frame f;
      ASSERT_TRUE(next_frame(*eps[k], f));
      const auto from = static_cast<int>(f.id - 0x100);
      ASSERT_TRUE(from >= 0 && from < kN);
      EXPECT_NE(from, k) << "endpoint " << k << " got its own frame";
      EXPECT_FALSE(seen[from]) << "duplicate from " << from;
      seen[from] = true;
    }
    EXPECT_TRUE(nothing_pending(*eps[k]));
    EXPECT_EQ(eps[k]->peer_count(), static_cast<std::size_t>(kN - 1));
  }
}

TEST(LocalBus, LateJoinerGetsOnlyLaterFrames) {
  const std::string name = bus_name();
  auto a = join(name);
  auto w = join(name);
  ASSERT_TRUE(a && w);
  ASSERT_EQ(a->send(Frame::classic(0x1, {})), TxStatus::kSent);
  auto b = join(name);
  ASSERT_TRUE(b);
  ASSERT_EQ(a->send(Frame::classic(0x2, {})), TxStatus::kSent);  // a accepts b first
  Frame f;
  ASSERT_TRUE(next_frame(*b, f));
  EXPECT_EQ(f.id, 0x2U);
  ASSERT_TRUE(next_frame(*w, f));
  EXPECT_EQ(f.id, 0x1U);
  ASSERT_TRUE(next_frame(*w, f));
  EXPECT_EQ(f.id, 0x2U);
}

TEST(LocalBus, LeavingPeerIsDroppedFromTheMesh) {
  const std::string name = bus_name();
  auto a = join(name);
  auto b = join(name);
  auto c = join(name);
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(a->peer_count(), 2U);
  b.reset();
  ASSERT_EQ(a->send(Frame::classic(0x3, {})), TxStatus::kSent);
  Frame f;
  ASSERT_TRUE(next_frame(*c, f));
  EXPECT_EQ(f.id, 0x3U);
  // c learns of b's departure when it reads b's end of stream.
  EXPECT_TRUE(nothing_pending(*c));
  EXPECT_EQ(c->peer_count(), 1U);
  EXPECT_EQ(a->peer_count(), 1U);
}

TEST(LocalBus, StaleSocketOfACrashedProcessIsRemoved) {
  const std::string name = bus_name();
  auto a = join(name);
  ASSERT_TRUE(a);
  const std::string stale = local_bus_directory(name) + "/99999999-0.sock";
  {
    const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, stale.c_str(), sizeof addr.sun_path - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);  // bound, never listened, closed: what a crash leaves behind
  }
  auto b = join(name);
  ASSERT_TRUE(b);
  EXPECT_NE(::access(stale.c_str(), F_OK), 0);
  EXPECT_EQ(b->peer_count(), 1U);
  ASSERT_EQ(b->send(Frame::classic(0x4, {})), TxStatus::kSent);
  Frame f;
  ASSERT_TRUE(next_frame(*a, f));
  EXPECT_EQ(f.id, 0x4U);
}

TEST(LocalBus, MalformedMessagesAreCountedAndDropped) {
  const std::string name = bus_name();
  auto a = join(name);
  ASSERT_TRUE(a);
  const int raw = raw_connect(a->socket_path());
  ASSERT_GE(raw, 0);
  std::uint8_t junk[200];
  std::memset(junk, 0xFF, sizeof junk);
  Frame bad_len = Frame::classic(0x5, {});
  bad_len.len = 9;
  Frame bad_fd_len = Frame::fd(0x5, {});
  bad_fd_len.len = 200;
  Frame good = Frame::classic(0x6, {1, 2, 3});
  ASSERT_EQ(::send(raw, junk, 5, 0), 5);                  // too short
  ASSERT_EQ(::send(raw, junk, sizeof junk, 0), 200);      // too long
  ASSERT_EQ(::send(raw, junk, 0, 0), 0);                  // empty
  ASSERT_EQ(::send(raw, &bad_len, kClassicMtu, 0), 16);   // classic len 9
  ASSERT_EQ(::send(raw, &bad_fd_len, kFdMtu, 0), 72);     // FD len 200
  ASSERT_EQ(::send(raw, junk, kFdMtu, 0), 72);            // all ones: len 255
  ASSERT_EQ(::send(raw, &good, kClassicMtu, 0), 16);
  Frame f;
  ASSERT_TRUE(next_frame(*a, f));
  EXPECT_TRUE(same_frame(f, good));
  EXPECT_EQ(a->counters().rx_malformed, 6U);
  EXPECT_EQ(a->counters().rx_dropped, 6U);
  EXPECT_EQ(a->counters().rx_frames, 1U);
  // The misbehaving peer hanging up is just a peer leaving.
  ::close(raw);
  EXPECT_TRUE(nothing_pending(*a));
  EXPECT_EQ(a->peer_count(), 0U);
}

TEST(LocalBus, SendNeverBlocksOnAPeerThatDoesNotRead) {
  const std::string name = bus_name();
  auto a = join(name);
  auto sleeper = join(name);
  ASSERT_TRUE(a && sleeper);
  constexpr int kFrames = 5000;
  for (int k = 0; k < kFrames; ++k) {
    ASSERT_EQ(a->send(Frame::classic(0x300, {static_cast<std::uint8_t>(k)})), TxStatus::kSent);
  }
  const Counters c = a->counters();
  EXPECT_EQ(c.tx_frames, static_cast<std::uint64_t>(kFrames));
  EXPECT_GT(c.tx_dropped, 0U);
  std::uint64_t got = 0;
  Received rx;
  std::uint8_t expect = 0;
  while (sleeper->receive(rx) == RxStatus::kFrame) {
    EXPECT_EQ(rx.frame.data[0], expect);  // what arrives is the in-order head of the burst
    ++expect;
    ++got;
  }
  EXPECT_EQ(got + c.tx_dropped, static_cast<std::uint64_t>(kFrames));
}

TEST(LocalBus, ProcessesShareTheBus) {
  const std::string name = bus_name();
  auto a = join(name);
  ASSERT_TRUE(a);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The child echoes one frame back with id + 1, then leaves. No gtest assertions here.
    (void)a.release();  // the parent's endpoint: its destructor would unlink the parent's socket
    LocalOpenResult r = open_local(name);
    if (!r.endpoint) ::_exit(10);
    int code = 0;
    Frame f;
    if (!next_frame(*r.endpoint, f, 5000)) {
      code = 11;
    } else {
      f.id += 1;
      code = r.endpoint->send(f) == TxStatus::kSent ? 0 : 12;
    }
    r.endpoint.reset();  // leave the bus properly: unlinks the child's socket
    ::_exit(code);
  }
  // Wait for the child to join, then talk.
  const std::int64_t deadline = now_monotonic_ms() + 5000;
  while (a->peer_count() < 1 && now_monotonic_ms() < deadline) {
    pollfd p{a->poll_fd(), POLLIN, 0};
    ::poll(&p, 1, 100);
  }
  ASSERT_EQ(a->peer_count(), 1U);
  ASSERT_EQ(a->send(Frame::classic(0x400, {0xCA, 0xFE})), TxStatus::kSent);
  Frame f;
  ASSERT_TRUE(next_frame(*a, f, 5000));
  EXPECT_EQ(f.id, 0x401U);
  EXPECT_EQ(f.data[1], 0xFE);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  a.reset();
  EXPECT_NE(::access(local_bus_directory(name).c_str(), F_OK), 0) << "bus directory left behind";
}

TEST(LocalBus, TwoBusesAreSeparate) {
  const std::string name = bus_name();
  auto a = join(name + "-x");
  auto b = join(name + "-y");
  auto w = join(name + "-x");
  ASSERT_TRUE(a && b && w);
  ASSERT_EQ(a->send(Frame::classic(0x7, {})), TxStatus::kSent);
  Frame f;
  ASSERT_TRUE(next_frame(*w, f));
  EXPECT_TRUE(nothing_pending(*b));
  EXPECT_EQ(b->peer_count(), 0U);
}

TEST(LocalBus, BadNamesAreRefused) {
  for (const char* bad : {"", "../up", "a/b", ".hidden", "sp ace"}) {
    LocalOpenResult r = open_local(bad);
    EXPECT_FALSE(r.endpoint) << bad;
    EXPECT_FALSE(r.error.empty());
  }
}

}  // namespace
}  // namespace laprob::can::test
