// SocketCAN-only behaviour, on a real vcan inside the UML guest (hil/uml/run-in-uml): interface
// capabilities, an interface going down and up, kernel queue overflow, what open() refuses.

#include <cerrno>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "bus_test_support.hpp"
#include "conformance.hpp"

namespace laprob::can::test {
namespace {

std::string iface() { return conformance_spec().substr(std::string("socketcan:").size()); }

int ip_link(const std::string& args) { return std::system(("ip link set " + iface() + " " + args).c_str()); }

class SocketCanGuest : public ::testing::Test {
 protected:
  // Leave the interface as the next test expects it: up, CAN FD MTU.
  void TearDown() override {
    ip_link("down");
    ip_link("mtu 72");
    ip_link("up");
  }
};

TEST_F(SocketCanGuest, FdFollowsTheInterfaceMtu) {
  auto a = open_or_fail(conformance_spec());
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->fd_enabled()) << "run-in-uml gives vcan0 an MTU of 72";
  // vcan takes a new MTU only while down.
  ASSERT_EQ(ip_link("down"), 0);
  ASSERT_EQ(ip_link("mtu 16"), 0);
  ASSERT_EQ(ip_link("up"), 0);
  auto classic = open_or_fail(conformance_spec());
  ASSERT_TRUE(classic);
  EXPECT_FALSE(classic->fd_enabled());
  EXPECT_EQ(classic->send(Frame::fd(0x1, {1})), TxStatus::kInvalidFrame);
  classic.reset();
  a.reset();
  ASSERT_EQ(ip_link("down"), 0);
  ASSERT_EQ(ip_link("mtu 72"), 0);
}

TEST_F(SocketCanGuest, InterfaceDownIsAnEventAndASendError) {
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec());
  ASSERT_TRUE(a && b);
  ASSERT_EQ(ip_link("down"), 0);
  // Bound sockets learn of it (NETDEV_DOWN sets ENETDOWN on them).
  Event e;
  ASSERT_TRUE(next_event(*b, e));
  EXPECT_EQ(e.kind, EventKind::kInterfaceDown);
  EXPECT_EQ(e.sys_errno, ENETDOWN);
  EXPECT_GT(e.timestamp_ns, 0);
  // Sending fails, and the failure comes back as an event too.
  EXPECT_EQ(a->send(Frame::classic(0x10, {1})), TxStatus::kError);
  EXPECT_NE(a->last_error().find("Network is down"), std::string::npos) << a->last_error();
  EXPECT_EQ(a->counters().tx_dropped, 1U);
  bool saw_down = false;
  Received rx;
  while (a->receive(rx) == RxStatus::kEvent) {
    saw_down = saw_down || rx.event.kind == EventKind::kInterfaceDown;
  }
  EXPECT_TRUE(saw_down);
  // A new endpoint on a down interface opens, and says so.
  auto c = open_or_fail(conformance_spec());
  ASSERT_TRUE(c);
  ASSERT_EQ(c->receive(rx), RxStatus::kEvent);
  EXPECT_EQ(rx.event.kind, EventKind::kInterfaceDown);
  // Back up: traffic flows again on the same sockets.
  ASSERT_EQ(ip_link("up"), 0);
  while (b->receive(rx) != RxStatus::kWouldBlock) {
  }
  ASSERT_EQ(a->send(Frame::classic(0x11, {2})), TxStatus::kSent) << a->last_error();
  Frame f;
  ASSERT_TRUE(next_frame(*b, f));
  EXPECT_EQ(f.id, 0x11U);
}

TEST_F(SocketCanGuest, KernelQueueOverflowIsCountedAndReported) {
  OpenOptions small;
  small.rx_buffer_bytes = 4096;  // the kernel doubles it; a few frames fit
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec(), small);
  ASSERT_TRUE(a && b);
  constexpr int kFrames = 500;
  for (int k = 0; k < kFrames; ++k) {
    TxStatus s = a->send(Frame::classic(0x20, {static_cast<std::uint8_t>(k)}));
    ASSERT_NE(s, TxStatus::kError) << a->last_error();
  }
  std::uint64_t frames = 0;
  std::uint64_t lost = 0;
  Received rx;
  for (RxStatus s; (s = b->receive(rx)) != RxStatus::kWouldBlock;) {
    if (s == RxStatus::kFrame) {
      ++frames;
    } else {
      ASSERT_EQ(rx.event.kind, EventKind::kRxOverflow) << describe(rx.event);
      EXPECT_GT(rx.event.count, 0U);
      lost += rx.event.count;
    }
  }
  // The overflow shows with the next frame that does arrive; send one now the queue is empty.
  ASSERT_EQ(a->send(Frame::classic(0x21, {})), TxStatus::kSent);
  for (;;) {
    const RxStatus s = receive_within(*b, rx);
    ASSERT_NE(s, RxStatus::kWouldBlock);
    if (s == RxStatus::kEvent) {
      ASSERT_EQ(rx.event.kind, EventKind::kRxOverflow);
      lost += rx.event.count;
      continue;
    }
    if (rx.frame.id == 0x21U) break;
    ++frames;
  }
  EXPECT_GT(lost, 0U);
  EXPECT_GT(frames, 0U);
  EXPECT_EQ(b->counters().rx_dropped, lost);
  EXPECT_EQ(frames + lost, static_cast<std::uint64_t>(a->counters().tx_frames) - 1U);
}

TEST_F(SocketCanGuest, OpenRefusesMissingAndNonCanInterfaces) {
  OpenResult r = open("socketcan:nosuch0");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error.find("no network interface 'nosuch0'"), std::string::npos) << r.error;
  r = open("socketcan:lo");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error.find("not a CAN interface"), std::string::npos) << r.error;
}

TEST_F(SocketCanGuest, TheLocalBusWorksInTheGuestToo) {
  auto a = open_or_fail("local:guest");
  auto b = open_or_fail("local:guest");
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->send(Frame::classic(0x30, {})), TxStatus::kSent);
  Frame f;
  ASSERT_TRUE(next_frame(*b, f));
}

}  // namespace
}  // namespace laprob::can::test
