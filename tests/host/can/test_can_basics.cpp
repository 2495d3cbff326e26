// Frames, filters, spec strings, candump text and error-frame decoding: pure functions.

#include <gtest/gtest.h>

#include "laprob/can/candump_format.hpp"
#include "laprob/can/event.hpp"
#include "laprob/can/filter.hpp"
#include "laprob/can/spec.hpp"
#include "laprob/can/transport.hpp"

namespace laprob::can {
namespace {

TEST(Spec, ParsesBothTransports) {
  SpecResult s = parse_spec("socketcan:vcan0");
  ASSERT_TRUE(s.spec) << s.error;
  EXPECT_EQ(s.spec->kind, TransportKind::kSocketCan);
  EXPECT_EQ(s.spec->name, "vcan0");
  EXPECT_EQ(to_string(*s.spec), "socketcan:vcan0");
  s = parse_spec("local:bus_0.a-b");
  ASSERT_TRUE(s.spec) << s.error;
  EXPECT_EQ(s.spec->kind, TransportKind::kLocal);
  EXPECT_EQ(s.spec->name, "bus_0.a-b");
  EXPECT_TRUE(parse_spec("socketcan:can-fd.1").spec);
  EXPECT_TRUE(parse_spec("socketcan:abcdefghijklmno").spec);  // 15 characters
}

TEST(Spec, RejectsEverythingElseWithAClearMessage) {
  for (const char* bad : {"", "vcan0", ":", "socketcan:", "local:", "can:vcan0", "SOCKETCAN:vcan0",
                          "socketcan:abcdefghijklmnop", "socketcan:a/b", "socketcan:a b",
                          "socketcan:a:b", "socketcan:..", "local:.x", "local:a/b", "local:../x",
                          "local:a b", "local:\xc3\xa9"}) {
    const SpecResult s = parse_spec(bad);
    EXPECT_FALSE(s.spec) << "accepted '" << bad << "'";
    EXPECT_FALSE(s.error.empty());
    EXPECT_NE(s.error.find(bad), std::string::npos) << s.error;
  }
  const std::string unknown = parse_spec("udp:127.0.0.1").error;
  EXPECT_NE(unknown.find("socketcan:<ifname>"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("local:<name>"), std::string::npos) << unknown;
  const std::string bare = parse_spec("vcan0").error;
  EXPECT_NE(bare.find("no transport prefix"), std::string::npos) << bare;
  EXPECT_FALSE(parse_spec(std::string(65, 'a').insert(0, "local:")).spec);
  EXPECT_TRUE(parse_spec(std::string(64, 'a').insert(0, "local:")).spec);
}

TEST(Open, RefusesBadSpecsWithTheParserMessage) {
  const OpenResult r = open("tcp:1234");
  EXPECT_FALSE(r);
  EXPECT_NE(r.error.find("unknown transport"), std::string::npos) << r.error;
}

TEST(Open, SocketcanFailsCleanlyWhereThereIsNoCanOrNoInterface) {
  // On these machines the kernel has no CAN; in the UML guest the interface does not exist.
  const OpenResult r = open("socketcan:laprobnone0");
  ASSERT_FALSE(r);
  const bool no_can = r.error.find("this kernel has no CAN support") != std::string::npos;
  const bool no_if = r.error.find("no network interface 'laprobnone0'") != std::string::npos;
  EXPECT_TRUE(no_can || no_if) << r.error;
  if (no_can) {
    EXPECT_NE(r.error.find("local:<name>"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("UML"), std::string::npos) << r.error;
  }
}

TEST(Frame, FactoriesPickTheFormat) {
  const Frame s = Frame::classic(0x123, {1, 2, 3});
  EXPECT_FALSE(s.is_extended());
  EXPECT_FALSE(s.is_fd());
  EXPECT_EQ(s.len, 3);
  EXPECT_EQ(s.wire_size(), kClassicMtu);
  const Frame e = Frame::classic(0x800, {});
  EXPECT_TRUE(e.is_extended());
  EXPECT_EQ(e.arbitration_id(), 0x800U);
  const Frame big = Frame::classic(0x1, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  EXPECT_EQ(big.len, 8);  // clipped
  const Frame f = Frame::fd(0x10, {1, 2, 3}, kFdBrs | 0x80);
  EXPECT_TRUE(f.is_fd());
  EXPECT_EQ(f.flags, kFdBrs | kFdFdf);
  EXPECT_EQ(f.wire_size(), kFdMtu);
}

TEST(Frame, CheckFindsWhatTheKernelWouldRefuse) {
  Frame f = Frame::classic(0x1, {});
  EXPECT_EQ(check_frame(f), FrameCheck::kOk);
  f.len = 9;
  EXPECT_EQ(check_frame(f), FrameCheck::kClassicTooLong);
  f.len = 8;
  f.len8_dlc = 12;
  EXPECT_EQ(check_frame(f), FrameCheck::kOk);
  f.len8_dlc = 3;
  EXPECT_EQ(check_frame(f), FrameCheck::kBadLen8Dlc);
  Frame d = Frame::fd(0x1, {});
  d.len = 64;
  EXPECT_EQ(check_frame(d), FrameCheck::kOk);
  d.len = 65;
  EXPECT_EQ(check_frame(d), FrameCheck::kFdTooLong);
  d.len = 1;
  d.id |= kRtrFlag;
  EXPECT_EQ(check_frame(d), FrameCheck::kFdRemote);
  EXPECT_TRUE(is_valid_fd_len(12));
  EXPECT_TRUE(is_valid_fd_len(64));
  EXPECT_FALSE(is_valid_fd_len(13));
  EXPECT_FALSE(is_valid_fd_len(65));
}

TEST(Frame, SameFrameIgnoresBytesPastLen) {
  Frame a = Frame::classic(0x5, {1, 2});
  Frame b = a;
  b.data[5] = 9;
  EXPECT_TRUE(same_frame(a, b));
  b.data[1] = 3;
  EXPECT_FALSE(same_frame(a, b));
  EXPECT_FALSE(same_frame(Frame::classic(0x5, {1}), Frame::fd(0x5, {1})));
}

TEST(Filter, MatchesLikeCanRaw) {
  const Filter s = Filter::standard(0x123);
  EXPECT_TRUE(filter_matches(s, 0x123));
  EXPECT_FALSE(filter_matches(s, 0x124));
  EXPECT_FALSE(filter_matches(s, 0x123 | kEffFlag));
  EXPECT_FALSE(filter_matches(s, 0x123 | kRtrFlag));
  const Filter e = Filter::extended(0x123);
  EXPECT_TRUE(filter_matches(e, 0x123 | kEffFlag));
  EXPECT_FALSE(filter_matches(e, 0x123));
  const Filter any_format = Filter::masked(0x120, 0x7F0);
  EXPECT_TRUE(filter_matches(any_format, 0x12F));
  EXPECT_TRUE(filter_matches(any_format, 0x125 | kEffFlag));
  EXPECT_FALSE(filter_matches(any_format, 0x130));
  EXPECT_FALSE(filter_matches(s.inverted(), 0x123));
  EXPECT_TRUE(filter_matches(s.inverted(), 0x124));
  EXPECT_TRUE(filter_matches(Filter{}, 0x1FFFFFFF | kEffFlag));
}

TEST(Filter, ListsAndErrorMasks) {
  const Frame f = Frame::classic(0x10, {});
  EXPECT_TRUE(frame_passes(pass_all_filters(), 0, f));
  EXPECT_FALSE(frame_passes({}, err::kAll, f));
  EXPECT_TRUE(frame_passes({Filter::standard(0x11), Filter::standard(0x10)}, 0, f));
  const Frame error = make_error_frame(err::kBusOff);
  EXPECT_FALSE(frame_passes(pass_all_filters(), 0, error));
  EXPECT_TRUE(frame_passes({}, err::kBusOff, error));
  EXPECT_FALSE(frame_passes(pass_all_filters(), err::kCrtl, error));
}

TEST(CandumpFormat, PrintsAsCanUtils) {
  // Strings as candump -L of can-utils 2020.11 printed them on vcan0 in the UML guest.
  EXPECT_EQ(format_frame(Frame::classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF})), "123#DEADBEEF");
  EXPECT_EQ(format_frame(Frame::classic(0x12345678, {0x01})), "12345678#01");
  EXPECT_EQ(format_frame(Frame::fd(0x123, {0xAA, 0xBB}, kFdBrs)), "123##5AABB");
  EXPECT_EQ(format_frame(Frame::fd(0x456, {0x11, 0x22})), "456##41122");
  Frame rtr;
  rtr.id = 0x321 | kRtrFlag;
  EXPECT_EQ(format_frame(rtr), "321#R");
  rtr.len = 3;
  EXPECT_EQ(format_frame(rtr), "321#R3");
  EXPECT_EQ(format_frame(Frame::classic(0x7, {})), "007#");
  EXPECT_EQ(format_frame(make_error_frame(err::kBusOff)), "20000040#0000000000000000");
  EXPECT_EQ(format_log_line(1700000000123456789, "vcan0", Frame::classic(0x1, {0x02})),
            "(1700000000.123456) vcan0 001#02");
  EXPECT_EQ(format_log_line(1000002000, "bus0", Frame::classic(0x1, {})), "(0000000001.000002) bus0 001#");
}

TEST(CandumpFormat, ParsesCansendSyntaxAndRoundTrips) {
  for (const char* text : {"123#DEADBEEF", "12345678#01", "123##5AABB", "123##4", "321#R", "321#R3",
                           "7FF#0102030405060708", "1FFFFFFF#", "123#0102030405060708_C",
                           "123##5000102030405060708090A0B", "20000040#0000000000000000"}) {
    const std::optional<Frame> f = parse_frame(text);
    ASSERT_TRUE(f) << text;
    EXPECT_EQ(format_frame(*f), text);
  }
  const std::optional<Frame> dotted = parse_frame("123#DE.AD.BE.EF");
  ASSERT_TRUE(dotted);
  EXPECT_EQ(format_frame(*dotted), "123#DEADBEEF");
  const std::optional<Frame> brs = parse_frame("123##1AA");
  ASSERT_TRUE(brs);
  EXPECT_EQ(brs->flags, kFdBrs | kFdFdf);
  for (const char* bad : {"", "123", "12#00", "1234#00", "800#00", "123#0", "123#XY",
                          "123#010203040506070809", "123#R9", "123##", "123##1AABBCCDDEEFF112233", "G23#00", "20000040##100"}) {
    EXPECT_FALSE(parse_frame(bad)) << bad;
  }
}

TEST(ErrorFrames, DecodeIntoTypedEventsMostSevereFirst) {
  Event out[kMaxEventsPerErrorFrame];
  EXPECT_EQ(decode_error_frame(Frame::classic(0x1, {}), 5, out), 0U);

  Frame f = make_error_frame(err::kBusOff | err::kCrtl | err::kCnt,
                             err::kCrtlTxPassive | err::kCrtlRxWarning, 255, 100);
  ASSERT_EQ(decode_error_frame(f, 42, out), 3U);
  EXPECT_EQ(out[0].kind, EventKind::kBusOff);
  EXPECT_EQ(out[1].kind, EventKind::kErrorPassive);
  EXPECT_EQ(out[1].detail, err::kCrtlTxPassive);
  EXPECT_EQ(out[2].kind, EventKind::kErrorWarning);
  EXPECT_EQ(out[2].detail, err::kCrtlRxWarning);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(out[i].has_counters);
    EXPECT_EQ(out[i].tx_errors, 255);
    EXPECT_EQ(out[i].rx_errors, 100);
    EXPECT_EQ(out[i].timestamp_ns, 42);
  }

  f = make_error_frame(err::kTxTimeout | err::kAck | err::kProt | err::kTrx | err::kLostArb |
                       err::kBusError | err::kRestarted | err::kCrtl,
                       err::kCrtlRxOverflow);
  f.data[0] = 7;
  f.data[2] = 0x08;
  f.data[3] = 0x18;
  f.data[4] = 0x04;
  const std::size_t n = decode_error_frame(f, 0, out);
  ASSERT_EQ(n, 8U);
  EXPECT_EQ(out[0].kind, EventKind::kControllerProblem);
  EXPECT_EQ(out[0].detail, err::kCrtlRxOverflow);
  EXPECT_EQ(out[1].kind, EventKind::kTxTimeout);
  EXPECT_EQ(out[2].kind, EventKind::kNoAck);
  EXPECT_EQ(out[3].kind, EventKind::kProtocolViolation);
  EXPECT_EQ(out[3].detail, 0x08);
  EXPECT_EQ(out[3].location, 0x18);
  EXPECT_EQ(out[4].kind, EventKind::kTransceiver);
  EXPECT_EQ(out[5].kind, EventKind::kLostArbitration);
  EXPECT_EQ(out[5].detail, 7);
  EXPECT_EQ(out[6].kind, EventKind::kBusError);
  EXPECT_EQ(out[7].kind, EventKind::kRestarted);
  EXPECT_FALSE(out[0].has_counters);

  ASSERT_EQ(decode_error_frame(make_error_frame(err::kCrtl, err::kCrtlActive), 0, out), 1U);
  EXPECT_EQ(out[0].kind, EventKind::kErrorActive);
  ASSERT_EQ(decode_error_frame(make_error_frame(err::kCnt, 0, 97, 3), 0, out), 1U);
  EXPECT_EQ(out[0].kind, EventKind::kErrorWarning);  // counters alone tell the state
  ASSERT_EQ(decode_error_frame(make_error_frame(0x400000), 0, out), 1U);  // unknown class
  EXPECT_EQ(out[0].kind, EventKind::kControllerProblem);
  Frame short_frame = make_error_frame(err::kCnt, 0, 200, 200);
  short_frame.len = 2;  // a short error frame must not read stale bytes as counters
  ASSERT_EQ(decode_error_frame(short_frame, 0, out), 1U);
  EXPECT_EQ(out[0].tx_errors, 0);
}

TEST(Events, DescribeNamesKindAndDetails) {
  Event e;
  e.kind = EventKind::kBusOff;
  EXPECT_EQ(describe(e), "bus-off");
  e.kind = EventKind::kErrorPassive;
  e.detail = err::kCrtlTxPassive;
  e.has_counters = true;
  e.tx_errors = 130;
  EXPECT_EQ(describe(e), "error-passive detail=0x20 tec=130 rec=0");
  Event d;
  d.kind = EventKind::kInterfaceDown;
  d.sys_errno = 100;  // ENETDOWN
  EXPECT_EQ(describe(d).rfind("interface-down errno=100", 0), 0U) << describe(d);
  EXPECT_STREQ(to_string(EventKind::kRxOverflow), "rx-overflow");
}

}  // namespace
}  // namespace laprob::can
