// HomeThenEnable against the real firmware in lockstep: from every starting state, through node
// restarts, and its failures with the reason.

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "laprob/protocol/ids.hpp"
#include "rig.hpp"

namespace laprob::wrist_link::test {
namespace {

namespace p = laprob::protocol;

std::size_t commands_sent(const Rig& rig, p::Command c) {
  std::size_t n = 0;
  const std::uint32_t id = p::make_can_id(p::MsgId::kModeCommand, 1);
  for (const FrameRecord& r : rig.sent()) {
    if (r.frame.id == id && r.frame.data[1] >> 4 == static_cast<std::uint8_t>(c)) ++n;
  }
  return n;
}

TEST(HomeThenEnable, FromBootHomesThenEnables) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  EXPECT_EQ(rig.procedure().phase(), ProcedurePhase::kDone);
  EXPECT_EQ(commands_sent(rig, p::Command::kHome), 1U);
  EXPECT_EQ(commands_sent(rig, p::Command::kEnable), 1U);
  const double s = static_cast<double>(rig.procedure().finished_ns() - rig.procedure().started_ns()) * 1e-9;
  EXPECT_GT(s, 0.5);
  EXPECT_LT(s, 5.0);
}

TEST(HomeThenEnable, FromEnabledDisablesAndHomesAgain) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  ASSERT_TRUE(rig.home_and_enable());
  EXPECT_EQ(commands_sent(rig, p::Command::kDisable), 1U);
  EXPECT_EQ(commands_sent(rig, p::Command::kHome), 2U);
  EXPECT_EQ(rig.link().state().mode(), p::WristState::kEnabled);
}

TEST(HomeThenEnable, FromAFaultClearsFirst) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  rig.link().stop_setpoints();
  rig.run_ms(50);
  ASSERT_EQ(rig.link().state().mode(), p::WristState::kFault);
  ASSERT_TRUE(rig.home_and_enable());
  EXPECT_EQ(commands_sent(rig, p::Command::kClearFault), 1U);
  EXPECT_EQ(commands_sent(rig, p::Command::kHome), 2U);
}

TEST(HomeThenEnable, ARestartWhileHomingStartsOver) {
  Rig rig;
  rig.procedure().start(rig.link(), rig.now());
  ASSERT_TRUE(rig.run_until([&] { return rig.procedure().phase() == ProcedurePhase::kHoming; }, 500));
  rig.run_ms(300);
  rig.node().reset();
  rig.run_until([&] { return !rig.procedure().running(); }, 10000);
  ASSERT_TRUE(rig.procedure().done()) << to_string(rig.procedure().error());
  EXPECT_EQ(rig.procedure().restarts(), 1);
  EXPECT_EQ(commands_sent(rig, p::Command::kHome), 2U);
  EXPECT_TRUE(rig.link().state().homed);
}

TEST(HomeThenEnable, AfterARestartTheOldSetpointDoesNotComeBack) {
  Rig rig;
  ASSERT_TRUE(rig.home_and_enable());
  p::Setpoint<double> bent{0.3, -0.3, 6.45e-3, 0.0};
  ASSERT_EQ(rig.link().set_setpoint(bent), SetpointCheck::kOk);
  rig.run_ms(500);
  rig.node().reset();
  rig.run_ms(100);
  ASSERT_FALSE(rig.link().state().homed);
  ASSERT_TRUE(rig.home_and_enable());
  // Enabled at home, with the home pose streamed: the wrist stays there.
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    rig.cycle();
    const auto& j = rig.link().state().joint.value;
    worst = std::max(worst, std::hypot(j.pitch_rad, j.yaw_rad));
  }
  EXPECT_LT(worst, 2e-3);
  EXPECT_DOUBLE_EQ(rig.link().setpoint().pitch_rad, 0.0);
}

TEST(HomeThenEnable, AnAbsentNodeFailsOffline) {
  LinkConfig c;
  c.node_id = 3;  // nobody
  Rig rig(wrist_node::NodeOptions{}, c);
  rig.procedure().start(rig.link(), rig.now());
  rig.run_until([&] { return !rig.procedure().running(); }, 2000);
  EXPECT_TRUE(rig.procedure().failed());
  EXPECT_EQ(rig.procedure().error(), ProcedureError::kNodeOffline);
}

TEST(HomeThenEnable, HomingTooSlowFails) {
  Rig rig;
  HomeEnableConfig c;
  c.homing_timeout_s = 0.2;
  rig.procedure() = HomeThenEnable(c);
  rig.procedure().start(rig.link(), rig.now());
  rig.run_until([&] { return !rig.procedure().running(); }, 2000);
  EXPECT_EQ(rig.procedure().error(), ProcedureError::kHomingTimeout);
  EXPECT_STREQ(to_string(rig.procedure().error()), "homing-timeout");
}

}  // namespace
}  // namespace laprob::wrist_link::test
