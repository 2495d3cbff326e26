// The bus-load budget computed from the table.

#include <gtest/gtest.h>

#include <cstdint>

#include "laprob/protocol/bus_load.hpp"
#include "laprob/protocol/message_table.hpp"

namespace laprob::protocol {
namespace {

TEST(BusLoad, WorstCaseFrameLengths) {
  // design.md section 6: standard ID 47 + 8n + floor((34 + 8n - 1) / 4).
  const std::uint32_t expect[] = {55, 65, 75, 85, 95, 105, 115, 125, 135};
  for (std::uint8_t n = 0; n <= 8; ++n) {
    EXPECT_EQ(worst_case_frame_bits(n), expect[n]) << int{n};
  }
  EXPECT_EQ(worst_case_frame_bits_extended(0), 80u);   // 67 + 0 + 13
  EXPECT_EQ(worst_case_frame_bits_extended(8), 160u);  // 67 + 64 + 29
}

TEST(BusLoad, DefaultScheduleFigure) {
  // Per 1 ms cycle, one node, worst-case stuffing:
  //   Setpoint, JointState, TipForce: 3 x 135                     = 405
  //   Heartbeat, MotorPosition, MotorCurrent: 3 x 135 / 10         =  40.5
  //   ModeCommand (2 bytes, <= 1 per 20 ms): 75 / 20               =   3.75
  //   ParamWrite (7 bytes, <= 1 per 50 ms): 125 / 50               =   2.5
  //   ParamReadRequest (1 byte, <= 1 per 50 ms): 65 / 50           =   1.3
  //   ParamResponse (8 bytes, one per request, <= 1 per 25 ms): 135 / 25 = 5.4
  //   Version (1 s): 135 / 1000                                    =   0.135
  //   total 458.585 bits per 1000-bit cycle = 45.86 %
  constexpr BusLoad b = kDefaultBusLoad;
  EXPECT_NEAR(b.bits_per_cycle, 458.585, 1e-9);
  EXPECT_NEAR(b.frames_per_cycle, 3.0 + 0.3 + 0.05 + 0.02 + 0.02 + 0.04 + 0.001, 1e-12);
  EXPECT_NEAR(b.load, 0.458585, 1e-12);
  EXPECT_LT(b.load, kMaxBusLoad);
  static_assert(kDefaultBusLoad.load < 0.5);
}

TEST(BusLoad, BreakdownSumsToTotal) {
  const Schedule s = default_schedule();
  double sum = 0.0;
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    EXPECT_EQ(s.period_us[i], kMessages[i].period_us);
    sum += message_bits_per_cycle(s, i);
  }
  EXPECT_NEAR(sum, kDefaultBusLoad.bits_per_cycle, 1e-9);
}

TEST(BusLoad, ScalesWithNodesAndBitrate) {
  const Schedule s = default_schedule();
  // A second wrist at the default rates does not fit a 1 Mbit/s classic-CAN bus.
  EXPECT_GT(bus_load(s, 2).load, kMaxBusLoad);
  EXPECT_NEAR(bus_load(s, 2).load, 2 * kDefaultBusLoad.load, 1e-12);
  EXPECT_NEAR(bus_load(s, 1, 500000).load, 2 * kDefaultBusLoad.load, 1e-12);
  // Two wrists at 500 Hz control (setpoint/state/force every 2 ms) are just over (51.2 %);
  // at 333 Hz (3 ms) they fit.
  Schedule slower = s;
  for (MsgId id : {MsgId::kSetpoint, MsgId::kJointState, MsgId::kTipForce}) {
    slower.period_us[message_index(id)] = 2000;
  }
  EXPECT_NEAR(bus_load(slower, 2).load, 0.51217, 1e-9);
  for (MsgId id : {MsgId::kSetpoint, MsgId::kJointState, MsgId::kTipForce}) {
    slower.period_us[message_index(id)] = 3000;
  }
  EXPECT_LT(bus_load(slower, 2).load, kMaxBusLoad);
  // An empty schedule is an idle bus.
  EXPECT_EQ(bus_load(Schedule{}).load, 0.0);
}

}  // namespace
}  // namespace laprob::protocol
