// The host's guard: nothing outside the protocol's Setpoint ranges or the configured workspace.

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "laprob/protocol/message_table.hpp"
#include "laprob/protocol/parameters.hpp"
#include "laprob/wrist_link/setpoint_guard.hpp"

namespace laprob::wrist_link {
namespace {

namespace p = laprob::protocol;

p::Setpoint<double> home() { return p::Setpoint<double>{0.0, 0.0, 6.45e-3, 0.0}; }

TEST(SetpointGuard, DefaultLimitsAreTheParameterDefaults) {
  const SetpointLimits l = default_setpoint_limits();
  EXPECT_DOUBLE_EQ(l.max_bend_rad, static_cast<double>(p::find_parameter(6)->default_value));
  EXPECT_DOUBLE_EQ(l.min_thrust_m, static_cast<double>(p::find_parameter(7)->default_value));
  EXPECT_DOUBLE_EQ(l.max_thrust_m, static_cast<double>(p::find_parameter(8)->default_value));
  EXPECT_DOUBLE_EQ(l.min_grip_rad, 0.0);
  EXPECT_DOUBLE_EQ(l.max_grip_rad, 1.0);
}

TEST(SetpointGuard, HomeIsAccepted) { EXPECT_EQ(check_setpoint(home(), default_setpoint_limits()), SetpointCheck::kOk); }

TEST(SetpointGuard, NotFiniteIsRefusedWithTheField) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  const char* names[] = {"Pitch", "Yaw", "Thrust", "Grip"};
  for (double v : bad) {
    for (int i = 0; i < 4; ++i) {
      p::Setpoint<double> sp = home();
      double* fields[] = {&sp.pitch_rad, &sp.yaw_rad, &sp.thrust_m, &sp.grip_rad};
      *fields[i] = v;
      const char* field = nullptr;
      EXPECT_EQ(check_setpoint(sp, default_setpoint_limits(), &field), SetpointCheck::kNotFinite);
      EXPECT_STREQ(field, names[i]);
    }
  }
}

TEST(SetpointGuard, ProtocolRangesComeFromTheMessageTable) {
  // With the workspace opened up to everything, exactly the table's [min, max] passes.
  SetpointLimits open;
  open.max_bend_rad = 10.0;
  open.min_thrust_m = -1.0;
  open.max_thrust_m = 1.0;
  open.min_grip_rad = -10.0;
  open.max_grip_rad = 10.0;
  const p::MessageDef& m = p::message_def(p::MsgId::kSetpoint);
  for (int i = 0; i < 4; ++i) {
    const p::SignalDef& s = m.signals[2 + i];
    for (double v : {s.min, s.max}) {
      p::Setpoint<double> sp = home();
      double* fields[] = {&sp.pitch_rad, &sp.yaw_rad, &sp.thrust_m, &sp.grip_rad};
      *fields[i] = v;
      EXPECT_EQ(check_setpoint(sp, open), SetpointCheck::kOk) << s.name << " = " << v;
    }
    for (double v : {std::nextafter(s.min, -1e9), std::nextafter(s.max, 1e9)}) {
      p::Setpoint<double> sp = home();
      double* fields[] = {&sp.pitch_rad, &sp.yaw_rad, &sp.thrust_m, &sp.grip_rad};
      *fields[i] = v;
      const char* field = nullptr;
      EXPECT_EQ(check_setpoint(sp, open, &field), SetpointCheck::kOutsideProtocol) << s.name << " = " << v;
      EXPECT_STREQ(field, s.name);
    }
  }
}

TEST(SetpointGuard, WorkspaceLimits) {
  const SetpointLimits l = default_setpoint_limits();
  const char* field = nullptr;
  p::Setpoint<double> sp = home();
  sp.pitch_rad = 1.2;
  sp.yaw_rad = 1.2;  // each within +-pi/2, the bend hypot(1.2, 1.2) = 1.70 > MaxBend
  EXPECT_EQ(check_setpoint(sp, l, &field), SetpointCheck::kOutsideWorkspace);
  EXPECT_STREQ(field, "Bend");
  sp = home();
  sp.thrust_m = 12e-3;  // in the protocol's 0..16 mm, beyond ThrustMax 7.2 mm
  EXPECT_EQ(check_setpoint(sp, l, &field), SetpointCheck::kOutsideWorkspace);
  EXPECT_STREQ(field, "Thrust");
  sp = home();
  sp.grip_rad = -0.2;  // in the protocol's -0.5..1, below GripMin 0
  EXPECT_EQ(check_setpoint(sp, l, &field), SetpointCheck::kOutsideWorkspace);
  EXPECT_STREQ(field, "Grip");
  EXPECT_STREQ(to_string(SetpointCheck::kOutsideWorkspace), "outside-workspace");
}

}  // namespace
}  // namespace laprob::wrist_link
