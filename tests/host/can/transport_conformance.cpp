// Behaviour every transport shares: what a SocketCAN raw socket on a vcan does. Negative checks use a
// witness: once endpoint W has received a later frame, every endpoint had its chance at the earlier ones.

#include <poll.h>

#include <cstring>

#include <gtest/gtest.h>

#include "bus_test_support.hpp"
#include "conformance.hpp"
#include "laprob/can/transport.hpp"

namespace laprob::can::test {
namespace {

constexpr std::uint32_t kSentinel = 0x7FF;

Frame numbered(std::uint32_t id, std::uint8_t n) { return Frame::classic(id, {n, 0xA5, 0x5A}); }

TEST(TransportConformance, OpensWithItsSpecAndBusName) {
  const std::string spec = conformance_spec();
  auto a = open_or_fail(spec);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->spec(), spec);
  EXPECT_EQ(spec.substr(spec.find(':') + 1), a->bus_name());
  EXPECT_GE(a->poll_fd(), 0);
  const Counters c = a->counters();
  EXPECT_EQ(c.tx_frames + c.rx_frames + c.rx_dropped + c.error_events, 0U);
}

TEST(TransportConformance, OthersReceiveInOrderSenderDoesNotByDefault) {
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec());
  auto c = open_or_fail(conformance_spec());
  ASSERT_TRUE(a && b && c);
  const Frame sent[] = {Frame::classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF}),
                        Frame::classic(0x1ABCDEF0, {1, 2}),
                        Frame::classic(0x7FF, {}),
                        Frame::classic(0x0, {1, 2, 3, 4, 5, 6, 7, 8})};
  Frame remote;
  remote.id = 0x321 | kRtrFlag;
  remote.len = 3;
  for (const Frame& f : sent) {
    ASSERT_EQ(a->send(f), TxStatus::kSent) << a->last_error();
  }
  ASSERT_EQ(a->send(remote), TxStatus::kSent);
  for (Transport* rx : {b.get(), c.get()}) {
    for (const Frame& f : sent) {
      Frame got;
      ASSERT_TRUE(next_frame(*rx, got));
      EXPECT_TRUE(same_frame(got, f)) << std::hex << got.id << " vs " << f.id;
      EXPECT_FALSE(got.is_fd());
    }
    Frame got;
    ASSERT_TRUE(next_frame(*rx, got));
    EXPECT_TRUE(got.is_remote());
    EXPECT_EQ(got.arbitration_id(), 0x321U);
    EXPECT_EQ(got.len, 3);
  }
  EXPECT_TRUE(sent[1].is_extended());
  EXPECT_TRUE(nothing_pending(*a));  // no echo of own frames (CAN_RAW_RECV_OWN_MSGS off)
  EXPECT_EQ(a->counters().tx_frames, 5U);
  EXPECT_EQ(b->counters().rx_frames, 5U);
  EXPECT_EQ(c->counters().rx_frames, 5U);
  EXPECT_EQ(b->counters().rx_dropped, 0U);
}

TEST(TransportConformance, ReceiveOwnEchoesOwnFrames) {
  OpenOptions own;
  own.receive_own = true;
  auto a = open_or_fail(conformance_spec(), own);
  auto b = open_or_fail(conformance_spec());
  ASSERT_TRUE(a && b);
  const Frame f = numbered(0x42, 1);
  ASSERT_EQ(a->send(f), TxStatus::kSent);
  Frame got;
  ASSERT_TRUE(next_frame(*a, got));
  EXPECT_TRUE(same_frame(got, f));
  ASSERT_TRUE(next_frame(*b, got));
  EXPECT_TRUE(same_frame(got, f));
}

TEST(TransportConformance, ReceiveOwnEchoesOwnErrorFramesAsEvents) {
  OpenOptions own;
  own.receive_own = true;
  auto a = open_or_fail(conformance_spec(), own);
  ASSERT_TRUE(a);
  ASSERT_EQ(a->send(make_error_frame(err::kBusOff)), TxStatus::kSent);
  Event e;
  ASSERT_TRUE(next_event(*a, e));
  EXPECT_EQ(e.kind, EventKind::kBusOff);
}

TEST(TransportConformance, LoopbackOffHidesFramesFromOthers) {
  OpenOptions quiet;
  quiet.loopback = false;
  auto a = open_or_fail(conformance_spec(), quiet);
  auto b = open_or_fail(conformance_spec());
  auto w = open_or_fail(conformance_spec());
  ASSERT_TRUE(a && b && w);
  ASSERT_EQ(a->send(numbered(0x10, 1)), TxStatus::kSent);
  ASSERT_EQ(w->send(numbered(kSentinel, 2)), TxStatus::kSent);
  Frame got;
  ASSERT_TRUE(next_frame(*b, got));
  EXPECT_EQ(got.id, kSentinel);  // a's frame never reached b
  EXPECT_TRUE(nothing_pending(*b));
}

TEST(TransportConformance, ExactFiltersTellStandardFromExtended) {
  OpenOptions filtered;
  filtered.filters = std::vector<Filter>{Filter::standard(0x123), Filter::extended(0x123),
                                         Filter::standard(kSentinel)};
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec(), filtered);
  ASSERT_TRUE(a && b);
  Frame remote123;
  remote123.id = 0x123 | kRtrFlag;
  const Frame ext123 = [] {
    Frame f = Frame::classic(0x123, {2});
    f.id |= kEffFlag;
    return f;
  }();
  for (const Frame& f : {Frame::classic(0x123, {1}), Frame::classic(0x124, {9}), ext123,
                         Frame::classic(0x1123, {9}), remote123, Frame::classic(kSentinel, {})}) {
    ASSERT_EQ(a->send(f), TxStatus::kSent);
  }
  const std::vector<Frame> got = frames_until(*b, kSentinel);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_EQ(got[0].id, 0x123U);
  EXPECT_EQ(got[1].id, 0x123U | kEffFlag);
}

TEST(TransportConformance, MaskedAndInvertedFilters) {
  OpenOptions range;
  range.filters = std::vector<Filter>{Filter::masked(0x120, 0x7F0), Filter::standard(kSentinel)};
  OpenOptions inverted;
  inverted.filters = std::vector<Filter>{Filter::standard(0x125).inverted()};
  auto a = open_or_fail(conformance_spec());
  auto r = open_or_fail(conformance_spec(), range);
  auto i = open_or_fail(conformance_spec(), inverted);
  ASSERT_TRUE(a && r && i);
  for (std::uint32_t id : {0x11FU, 0x120U, 0x125U, 0x12FU, 0x130U, kSentinel}) {
    ASSERT_EQ(a->send(Frame::classic(id, {})), TxStatus::kSent);
  }
  std::vector<std::uint32_t> ids;
  for (const Frame& f : frames_until(*r, kSentinel)) ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x120, 0x125, 0x12F}));
  ids.clear();
  for (const Frame& f : frames_until(*i, kSentinel)) ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x11F, 0x120, 0x12F, 0x130}));
}

TEST(TransportConformance, EmptyFilterListReceivesNoFrames) {
  OpenOptions none;
  none.filters = std::vector<Filter>{};
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec(), none);
  auto w = open_or_fail(conformance_spec());
  ASSERT_TRUE(a && b && w);
  ASSERT_EQ(a->send(numbered(0x1, 1)), TxStatus::kSent);
  ASSERT_EQ(a->send(numbered(kSentinel, 2)), TxStatus::kSent);
  EXPECT_TRUE(frames_until(*w, kSentinel).size() == 1U);
  EXPECT_TRUE(nothing_pending(*b));
  // Filters can change while open.
  ASSERT_TRUE(b->set_filters(pass_all_filters()));
  ASSERT_EQ(a->send(numbered(0x2, 3)), TxStatus::kSent);
  Frame got;
  ASSERT_TRUE(next_frame(*b, got));
  EXPECT_EQ(got.id, 0x2U);
}

TEST(TransportConformance, FdFramesReachFdEndpointsOnly) {
  auto a = open_or_fail(conformance_spec());
  ASSERT_TRUE(a);
  if (!a->fd_enabled()) {
    GTEST_SKIP() << a->spec() << " has no CAN FD (MTU 16)";
  }
  OpenOptions classic_only;
  classic_only.enable_fd = false;
  auto b = open_or_fail(conformance_spec());
  auto c = open_or_fail(conformance_spec(), classic_only);
  ASSERT_TRUE(b && c);
  EXPECT_FALSE(c->fd_enabled());
  Frame big = Frame::fd(0x1F0, {}, kFdBrs);
  big.len = 64;
  for (std::uint8_t k = 0; k < 64; ++k) big.data[k] = static_cast<std::uint8_t>(k * 3);
  const Frame small = Frame::fd(0x18DA00F1, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  ASSERT_EQ(a->send(big), TxStatus::kSent) << a->last_error();
  ASSERT_EQ(a->send(small), TxStatus::kSent) << a->last_error();
  ASSERT_EQ(a->send(Frame::classic(kSentinel, {7})), TxStatus::kSent);
  const std::vector<Frame> got = frames_until(*b, kSentinel);
  ASSERT_EQ(got.size(), 2U);
  EXPECT_TRUE(got[0].is_fd());
  EXPECT_EQ(got[0].flags, kFdBrs | kFdFdf);
  EXPECT_EQ(got[0].len, 64);
  EXPECT_EQ(std::memcmp(got[0].data, big.data, 64), 0);
  EXPECT_TRUE(same_frame(got[1], small));
  EXPECT_TRUE(got[1].is_extended());
  // The classic-only endpoint gets the classic frame only, and may not send FD.
  EXPECT_TRUE(frames_until(*c, kSentinel).empty());
  EXPECT_EQ(c->send(big), TxStatus::kInvalidFrame);
}

TEST(TransportConformance, TimestampsAreRealtimeOfArrival) {
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec());
  ASSERT_TRUE(a && b);
  const std::int64_t before = now_realtime_ns();
  ASSERT_EQ(a->send(numbered(0x55, 1)), TxStatus::kSent);
  ASSERT_EQ(a->send(numbered(0x56, 2)), TxStatus::kSent);
  Received r1;
  Received r2;
  ASSERT_EQ(receive_within(*b, r1), RxStatus::kFrame);
  ASSERT_EQ(receive_within(*b, r2), RxStatus::kFrame);
  const std::int64_t after = now_realtime_ns();
  EXPECT_GE(r1.timestamp_ns, before);
  EXPECT_LE(r1.timestamp_ns, after);
  EXPECT_LE(r1.timestamp_ns, r2.timestamp_ns);
  EXPECT_LE(r2.timestamp_ns, after);
}

TEST(TransportConformance, PollFdWakesForFramesAndQuietsWhenDrained) {
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec());
  ASSERT_TRUE(a && b);
  Received rx;
  while (b->receive(rx) != RxStatus::kWouldBlock) {
  }
  pollfd p{b->poll_fd(), POLLIN, 0};
  EXPECT_EQ(::poll(&p, 1, 0), 0);
  ASSERT_EQ(a->send(numbered(0x77, 1)), TxStatus::kSent);
  p.revents = 0;
  ASSERT_EQ(::poll(&p, 1, kWaitMs), 1);
  EXPECT_NE(p.revents & POLLIN, 0);
  ASSERT_EQ(b->receive(rx), RxStatus::kFrame);
  EXPECT_EQ(rx.frame.id, 0x77U);
  EXPECT_EQ(b->receive(rx), RxStatus::kWouldBlock);
  p.revents = 0;
  EXPECT_EQ(::poll(&p, 1, 0), 0);
}

TEST(TransportConformance, MalformedFramesAreRefusedBeforeTheBus) {
  auto a = open_or_fail(conformance_spec());
  ASSERT_TRUE(a);
  Frame too_long = Frame::classic(0x1, {});
  too_long.len = 9;
  EXPECT_EQ(a->send(too_long), TxStatus::kInvalidFrame);
  Frame fd_too_long = Frame::fd(0x1, {});
  fd_too_long.len = 65;
  EXPECT_EQ(a->send(fd_too_long), TxStatus::kInvalidFrame);
  Frame fd_remote = Frame::fd(0x1, {});
  fd_remote.id |= kRtrFlag;
  EXPECT_EQ(a->send(fd_remote), TxStatus::kInvalidFrame);
  EXPECT_FALSE(a->last_error().empty());
  EXPECT_EQ(a->counters().tx_frames, 0U);
}

TEST(TransportConformance, BurstOfFramesArrivesComplete) {
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec());
  ASSERT_TRUE(a && b);
  constexpr int kBurst = 100;  // 100 ms of a 1 kHz cycle's frame, well inside socket buffers
  for (int k = 0; k < kBurst; ++k) {
    ASSERT_EQ(a->send(Frame::classic(0x200, {static_cast<std::uint8_t>(k)})), TxStatus::kSent);
  }
  for (int k = 0; k < kBurst; ++k) {
    Frame got;
    ASSERT_TRUE(next_frame(*b, got)) << "frame " << k;
    EXPECT_EQ(got.data[0], static_cast<std::uint8_t>(k));
  }
  EXPECT_EQ(b->counters().rx_dropped, 0U);
}

TEST(TransportConformance, ErrorFramesOnTheBusBecomeTypedEvents) {
  OpenOptions no_errors;
  no_errors.error_mask = 0;
  OpenOptions bus_off_only;
  bus_off_only.error_mask = err::kBusOff;
  auto a = open_or_fail(conformance_spec());
  auto b = open_or_fail(conformance_spec());
  auto quiet = open_or_fail(conformance_spec(), no_errors);
  auto picky = open_or_fail(conformance_spec(), bus_off_only);
  ASSERT_TRUE(a && b && quiet && picky);
  const Frame passive = make_error_frame(err::kCrtl | err::kCnt, err::kCrtlTxPassive, 130, 7);
  const Frame bus_off = make_error_frame(err::kBusOff);
  ASSERT_EQ(a->send(passive), TxStatus::kSent) << a->last_error();
  ASSERT_EQ(a->send(bus_off), TxStatus::kSent) << a->last_error();
  ASSERT_EQ(a->send(numbered(kSentinel, 1)), TxStatus::kSent);

  Event e;
  ASSERT_TRUE(next_event(*b, e));
  EXPECT_EQ(e.kind, EventKind::kErrorPassive);
  EXPECT_EQ(e.detail, err::kCrtlTxPassive);
  EXPECT_TRUE(e.has_counters);
  EXPECT_EQ(e.tx_errors, 130);
  EXPECT_EQ(e.rx_errors, 7);
  EXPECT_GT(e.timestamp_ns, 0);
  ASSERT_TRUE(next_event(*b, e));
  EXPECT_EQ(e.kind, EventKind::kBusOff);
  EXPECT_EQ(b->counters().error_events, 2U);

  ASSERT_TRUE(next_event(*picky, e));
  EXPECT_EQ(e.kind, EventKind::kBusOff);
  EXPECT_TRUE(frames_until(*picky, kSentinel).empty());
  EXPECT_TRUE(frames_until(*quiet, kSentinel).empty());  // no event came before the sentinel
  EXPECT_TRUE(nothing_pending(*quiet));
}

}  // namespace
}  // namespace laprob::can::test
