// Safety behaviour, read as a specification: every fault puts the drive in the safe state
// (current commands zero, drive disabled), latches, is reported (code + bitmask), and clears
// only on an explicit ClearFault once its cause is gone. Lockstep plant, seeded, no sleeps.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "laprob/firmware/kinematics.hpp"

namespace laprob::firmware {
namespace {

using test::drive_safe;
using test::kDeg;

constexpr uint32_t kWatchdogTicks = 100;  // default command_timeout_s = 10 ms at 10 kHz

void expect_latched(sim::Lockstep& s, Fault f) {
  EXPECT_EQ(s.output().mode, Mode::kFault);
  EXPECT_TRUE(s.output().faults.has(f)) << "faults 0x" << std::hex << s.output().faults.mask;
  EXPECT_TRUE(drive_safe(s.output()));
  // Still latched and safe 50 ms later, with the host streaming good setpoints.
  s.stream(500, test::home_setpoint(s));
  EXPECT_EQ(s.output().mode, Mode::kFault);
  EXPECT_TRUE(s.output().faults.has(f));
  EXPECT_TRUE(drive_safe(s.output()));
}

// ---------------------------------------------------------------------------------------------
// Modes

TEST(Modes, BootEndsInDisabledOnTheFirstValidSample) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  s.tick(sim::HostInput{});
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
  EXPECT_TRUE(drive_safe(s.output()));
  EXPECT_FALSE(s.output().faults.any());
}

TEST(Modes, EnableBeforeHomingLatchesNotHomedAndStaysSafe) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  s.tick(sim::HostInput{});
  s.request(ModeRequest::kEnable);
  EXPECT_EQ(s.output().first_fault, Fault::kNotHomed);
  expect_latched(s, Fault::kNotHomed);
  s.request(ModeRequest::kClearFault);  // the cause was the request itself: gone
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
}

TEST(Modes, IllegalRequestsAreRefusedAndCounted) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  s.request(ModeRequest::kHome);  // homing only from Disabled
  EXPECT_EQ(s.output().last_request, RequestResult::kRefused);
  EXPECT_EQ(s.output().mode, Mode::kEnabled);
  s.request(ModeRequest::kClearFault);  // nothing to clear
  EXPECT_EQ(s.output().last_request, RequestResult::kRefused);
  EXPECT_EQ(s.controller().state().refused_requests, 2u);
  s.request(ModeRequest::kDisable);
  EXPECT_EQ(s.output().last_request, RequestResult::kAccepted);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
  EXPECT_TRUE(drive_safe(s.output()));
}

TEST(Modes, EnableHoldsTheWristWhereItIsWithoutAJump) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home(s);
  const MotorArray before = s.plant().state().position_m;
  s.request(ModeRequest::kEnable);
  s.stream(2000, test::home_setpoint(s));
  for (std::size_t m = 0; m < kMotorCount; ++m) {
    EXPECT_NEAR(s.plant().state().position_m[m], before[m], 30e-6f);
  }
}

// ---------------------------------------------------------------------------------------------
// Homing

TEST(Homing, FindsEachStopAndReferencesWithin30um) {
  const MotorArray starts[] = {{1.2e-3f, 1.5e-3f, 0.9e-3f}, {6.0e-3f, 3.0e-3f, 0.0f}, {7.5e-3f, 7.5e-3f, 7.5e-3f}};
  for (const MotorArray& start : starts) {
    sim::PlantConfig pc = sim::default_plant_config();
    pc.initial_position_m = start;
    pc.encoder_zero_m = start;  // the encoder counts from wherever the wrist powered up
    sim::Lockstep s(default_controller_config(), pc);
    test::home(s);
    EXPECT_EQ(s.controller().state().homing.phase, HomingPhase::kDone);
    for (std::size_t m = 0; m < kMotorCount; ++m) {
      EXPECT_TRUE(s.controller().state().homing.found[m]);
      // Reference: controller position vs the plant's true position (stop contact is ~17 um deep
      // at the 0.3 A threshold with the 2e5 N/m stop).
      EXPECT_NEAR(s.output().position_m[m], s.plant().state().position_m[m], 30e-6f);
      // And it ended at the home pose.
      EXPECT_NEAR(s.plant().state().position_m[m], s.controller().home_motor_m()[m], 30e-6f);
    }
  }
}

TEST(Homing, NoStopWithinTheTravelLatchesHomingFailed) {
  sim::PlantConfig pc = sim::default_plant_config();
  pc.initial_position_m = MotorArray{30e-3f, 30e-3f, 30e-3f};  // a broken coupling: no stop near
  pc.stroke_m = 60e-3f;
  sim::Lockstep s(default_controller_config(), pc);
  s.tick(sim::HostInput{});
  s.request(ModeRequest::kHome);
  s.run_until(80000, [](sim::Lockstep& x) { return x.output().mode != Mode::kHoming; });
  EXPECT_EQ(s.output().first_fault, Fault::kHomingFailed);
  EXPECT_FALSE(s.output().homed);
  expect_latched(s, Fault::kHomingFailed);
}

TEST(Homing, TakingTooLongLatchesHomingTimeout) {
  ControllerConfig c = default_controller_config();
  c.homing.timeout_s = 0.2f;
  sim::Lockstep s(c, sim::default_plant_config());
  s.tick(sim::HostInput{});
  s.request(ModeRequest::kHome);
  s.run_until(80000, [](sim::Lockstep& x) { return x.output().mode != Mode::kHoming; });
  EXPECT_EQ(s.output().first_fault, Fault::kHomingTimeout);
  expect_latched(s, Fault::kHomingTimeout);
}

// ---------------------------------------------------------------------------------------------
// Watchdog

TEST(Watchdog, CommandLossGivesSafeStateWithin10ms) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  // Last valid command now; then silence.
  s.request(ModeRequest::kNone);
  uint32_t ticks = 0;
  while (s.output().drive.enable && ticks < 10 * kWatchdogTicks) {
    s.tick(sim::HostInput{});
    ++ticks;
  }
  EXPECT_LE(ticks, kWatchdogTicks);
  EXPECT_GE(ticks, kWatchdogTicks - 1);
  EXPECT_EQ(s.output().first_fault, Fault::kCommandTimeout);
  expect_latched(s, Fault::kCommandTimeout);
  s.request(ModeRequest::kClearFault);  // a valid command: the cause is gone
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
}

TEST(Watchdog, TimeoutIsConfigurable3ms) {
  ControllerConfig c = default_controller_config();
  c.watchdog.command_timeout_s = 0.003f;
  sim::Lockstep s(c, sim::default_plant_config());
  test::home_and_enable(s);
  s.request(ModeRequest::kNone);
  uint32_t ticks = 0;
  while (s.output().drive.enable && ticks < 1000) {
    s.tick(sim::HostInput{});
    ++ticks;
  }
  EXPECT_LE(ticks, 30u);
  EXPECT_TRUE(s.output().faults.has(Fault::kCommandTimeout));
}

TEST(Watchdog, DoesNotTripWhileDisabled) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  s.run_until(5000, [](sim::Lockstep&) { return false; });
  for (int k = 0; k < 5000; ++k) s.tick(sim::HostInput{});
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
  EXPECT_FALSE(s.output().faults.any());
}

// ---------------------------------------------------------------------------------------------
// Over-current, stroke, following error

TEST(Limits, OverCurrentLatchesWithin3SamplesAndClearsOnlyWhenTheCurrentIsGone) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  s.plant().disturbance().injected_current_A[1] = 3.0f;  // a driver fault: 3 A the command never asked for
  const Setpoint sp = test::home_setpoint(s);
  uint32_t ticks = 0;
  while (s.output().mode == Mode::kEnabled && ticks < 100) {
    s.stream(1, sp);
    ++ticks;
  }
  EXPECT_LE(ticks, 4u);
  EXPECT_EQ(s.output().first_fault, Fault::kOverCurrent);
  expect_latched(s, Fault::kOverCurrent);
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kFault) << "the current is still there";
  EXPECT_EQ(s.output().last_request, RequestResult::kRefused);
  s.plant().disturbance().injected_current_A[1] = 0.0f;
  s.stream(20, sp);
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
  EXPECT_FALSE(s.output().faults.any());
}

TEST(Limits, StrokeLimitLatchesAndClearsOnlyAfterTheWristIsBackInside) {
  ControllerConfig c = default_controller_config();
  c.limits.following_error_m = 5e-3f;  // let the stroke check, not the following error, trip
  sim::Lockstep s(c, sim::default_plant_config());
  test::home_and_enable(s);
  // A hand pushes motor 3 upwards with 40 N (more than the 23 N the current limit allows).
  s.plant().disturbance().motor_load_N[2] = -40.0f;
  const Setpoint sp = test::home_setpoint(s);
  s.run_until(20000, [](sim::Lockstep& x) { return x.output().mode != Mode::kEnabled; });
  EXPECT_EQ(s.output().first_fault, Fault::kStrokeLimit);
  EXPECT_GT(s.output().position_m[2], c.limits.stroke_max_m[2]);
  expect_latched(s, Fault::kStrokeLimit);
  s.plant().disturbance().motor_load_N[2] = 0.0f;
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kFault) << "still beyond the soft limit";
  // Backdrive it by hand (zero current: the mechanism is backdrivable) to inside the stroke.
  s.plant().disturbance().motor_load_N[2] = 2.0f;
  s.run_until(20000, [&](sim::Lockstep& x) { return x.output().position_m[2] < c.limits.stroke_max_m[2] - 0.5e-3f; });
  s.plant().disturbance().motor_load_N[2] = 0.0f;
  s.stream(10, sp);
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
}

TEST(Limits, FollowingErrorLatchesWhenTheMotorCannotFollow) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  // 25 N against a 23 N current limit: the motor is pushed away slowly (0.5 mm for 5 ms trips
  // long before the 3.4 mm to the soft stroke limit).
  s.plant().disturbance().motor_load_N[0] = 25.0f;
  s.run_until(5000, [](sim::Lockstep& x) { return x.output().mode != Mode::kEnabled; });
  EXPECT_EQ(s.output().first_fault, Fault::kFollowingError);
  s.plant().disturbance().motor_load_N[0] = 0.0f;
  expect_latched(s, Fault::kFollowingError);
}

TEST(Limits, CurrentCommandNeverExceedsTheLimit) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  Setpoint sp = test::home_setpoint(s);
  sp.pose.w_x_rad = 80.0f * kDeg;
  float worst = 0.0f;
  for (int k = 0; k < 5000; ++k) {
    s.stream(1, sp);
    for (std::size_t m = 0; m < kMotorCount; ++m) worst = std::fmax(worst, std::fabs(s.output().drive.current_A[m]));
  }
  EXPECT_LE(worst, s.controller().config().limits.max_current_A);
  EXPECT_EQ(s.output().mode, Mode::kEnabled);
}

// ---------------------------------------------------------------------------------------------
// Bad setpoints: refused with their own fault, no motion, cleared only by a good setpoint.

void expect_refused(const ControllerConfig& c, const TaskPose& bad, Fault expected) {
  sim::Lockstep s(c, sim::default_plant_config());
  test::home_and_enable(s);
  const MotorArray before = s.plant().state().position_m;
  Setpoint sp;
  sp.pose = bad;
  s.stream(20, sp);
  EXPECT_EQ(s.output().first_fault, expected);
  EXPECT_EQ(s.output().mode, Mode::kFault);
  EXPECT_TRUE(drive_safe(s.output()));
  for (std::size_t m = 0; m < kMotorCount; ++m) {
    EXPECT_NEAR(s.plant().state().position_m[m], before[m], 5e-6f) << "no motion towards a bad setpoint";
  }
  // Clear with the bad setpoint still the latest: refused.
  s.stream(20, sp);
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kFault);
  // A good setpoint removes the cause; then the clear works.
  s.stream(20, test::home_setpoint(s));
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
}

TEST(Setpoints, NaNIsRefusedAsInvalid) {
  TaskPose p = default_controller_config().homing.home_pose;
  p.w_x_rad = std::numeric_limits<float>::quiet_NaN();
  expect_refused(default_controller_config(), p, Fault::kInvalidSetpoint);
}

TEST(Setpoints, BendBeyond90degIsRefusedAsInvalid) {
  TaskPose p = default_controller_config().homing.home_pose;
  p.w_x_rad = 70.0f * kDeg;
  p.w_y_rad = 70.0f * kDeg;  // |w| = 99 deg
  expect_refused(default_controller_config(), p, Fault::kInvalidSetpoint);
}

TEST(Setpoints, ThrustOutsideTheRangeIsRefusedAsInvalid) {
  TaskPose p = default_controller_config().homing.home_pose;
  p.thrust_m = 8.0e-3f;
  expect_refused(default_controller_config(), p, Fault::kInvalidSetpoint);
}

/// Searches a grid of poses (with the range limits opened) for one of the given status.
bool find_pose(const KinematicsConfig& k, KinematicsStatus wanted, TaskPose& out) {
  for (float s = 1.5e-3f; s <= 12.0e-3f; s += 0.25e-3f) {
    for (float bend = 0.0f; bend <= 110.0f * kDeg; bend += 5.0f * kDeg) {
      TaskPose p;
      p.w_x_rad = bend;
      p.thrust_m = s;
      MotorArray x{};
      if (kinematics_inverse(k, p, x) == wanted) {
        out = p;
        return true;
      }
    }
  }
  return false;
}

ControllerConfig opened_range() {
  ControllerConfig c = default_controller_config();
  c.kinematics.limits.max_bend_rad = 2.0f;
  c.kinematics.limits.min_thrust_m = 1.0e-3f;
  c.kinematics.limits.max_thrust_m = 13.0e-3f;
  return c;
}

TEST(Setpoints, UnreachablePoseIsRefusedAsUnreachable) {
  const ControllerConfig c = opened_range();
  TaskPose p;
  ASSERT_TRUE(find_pose(c.kinematics, KinematicsStatus::kUnreachable, p));
  expect_refused(c, p, Fault::kUnreachableSetpoint);
}

TEST(Setpoints, SingularPoseIsRefusedAsSingular) {
  const ControllerConfig c = opened_range();
  TaskPose p;
  ASSERT_TRUE(find_pose(c.kinematics, KinematicsStatus::kSingular, p));
  expect_refused(c, p, Fault::kSingularSetpoint);
}

TEST(Setpoints, ABadSetpointWhileDisabledIsNotAFaultButBlocksNothing) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home(s);
  Setpoint sp = test::home_setpoint(s);
  sp.pose.thrust_m = 9.0e-3f;
  s.stream(20, sp);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
  EXPECT_FALSE(s.output().faults.any());
  EXPECT_TRUE(s.output().active_causes.has(Fault::kInvalidSetpoint));
}

// ---------------------------------------------------------------------------------------------
// E-stop, bus-off, sensors

TEST(Estop, RequestLatchesUntilClearAndIgnoresEverythingElse) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  s.request(ModeRequest::kEstop);
  EXPECT_EQ(s.output().mode, Mode::kEstop);
  EXPECT_TRUE(drive_safe(s.output()));
  s.request(ModeRequest::kEnable);
  s.request(ModeRequest::kHome);
  s.stream(1000, test::home_setpoint(s));
  EXPECT_EQ(s.output().mode, Mode::kEstop);
  EXPECT_TRUE(drive_safe(s.output()));
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
  EXPECT_TRUE(s.output().homed);  // the reference survives an e-stop
}

TEST(Estop, InputActsWithinOneTickAndBlocksTheClearUntilReleased) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  s.plant().disturbance().estop_input = true;
  s.stream(1, test::home_setpoint(s));
  EXPECT_EQ(s.output().mode, Mode::kEstop);
  EXPECT_TRUE(drive_safe(s.output()));
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kEstop);
  s.plant().disturbance().estop_input = false;
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
}

TEST(Bus, BusOffGivesTheSafeStateAndLatches) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  sim::HostInput h;
  h.bus_off = true;
  s.tick(h);
  EXPECT_EQ(s.output().first_fault, Fault::kBusOff);
  EXPECT_TRUE(drive_safe(s.output()));
  // While the bus is still off the clear is refused.
  h.command_received = true;
  h.mode_request = ModeRequest::kClearFault;
  s.tick(h);
  EXPECT_EQ(s.output().mode, Mode::kFault);
  expect_latched(s, Fault::kBusOff);
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
}

TEST(Sensors, NaNCurrentLatchesAdcInvalid) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  s.plant().disturbance().adc_nan = true;
  s.stream(1, test::home_setpoint(s));
  EXPECT_EQ(s.output().first_fault, Fault::kAdcInvalid);
  expect_latched(s, Fault::kAdcInvalid);
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kFault);
  s.plant().disturbance().adc_nan = false;
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
}

TEST(Sensors, EncoderErrorLatchesAndDropsTheReference) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  s.plant().disturbance().encoder_fault = true;
  s.stream(1, test::home_setpoint(s));
  EXPECT_EQ(s.output().first_fault, Fault::kEncoderInvalid);
  EXPECT_FALSE(s.output().homed);
  expect_latched(s, Fault::kEncoderInvalid);
  s.plant().disturbance().encoder_fault = false;
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kDisabled);
  s.request(ModeRequest::kEnable);  // must home again
  EXPECT_TRUE(s.output().faults.has(Fault::kNotHomed));
}

TEST(Sensors, EncoderJumpLatchesEncoderInvalid) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  s.plant().mutable_state().position_m[0] += 2.0e-3f;  // 2 mm in 100 us: 20 m/s is not physical
  s.stream(1, test::home_setpoint(s));
  EXPECT_EQ(s.output().first_fault, Fault::kEncoderInvalid);
  EXPECT_TRUE(drive_safe(s.output()));
}

TEST(Config, InvalidConfigurationLatchesConfigInvalidAtBoot) {
  ControllerConfig c = default_controller_config();
  c.limits.over_current_A = 1.0f;  // below the command limit: nonsense
  sim::Lockstep s(c, sim::default_plant_config());
  EXPECT_FALSE(WristController().configure(c));
  s.tick(sim::HostInput{});
  EXPECT_EQ(s.output().first_fault, Fault::kConfigInvalid);
  EXPECT_TRUE(drive_safe(s.output()));
  s.request(ModeRequest::kClearFault);
  EXPECT_EQ(s.output().mode, Mode::kFault);
}

TEST(Config, ApplyConfigIsRefusedWhileDrivingAndKeepsTheReferenceWhenDisabled) {
  sim::Lockstep s(default_controller_config(), sim::default_plant_config());
  test::home_and_enable(s);
  ControllerConfig c = s.controller().config();
  c.watchdog.command_timeout_s = 0.05f;
  EXPECT_FALSE(s.controller().apply_config(c));
  s.request(ModeRequest::kDisable);
  EXPECT_TRUE(s.controller().apply_config(c));
  EXPECT_TRUE(s.output().homed);
  EXPECT_EQ(s.controller().config().watchdog.command_timeout_s, 0.05f);
}

TEST(Faults, ReportedAsCodeAndBitmask) {
  FaultSet f;
  f.set(Fault::kBusOff);
  f.set(Fault::kOverCurrent);
  EXPECT_EQ(f.mask, (1u << 8) | (1u << 3));
  EXPECT_EQ(f.first(), Fault::kOverCurrent);
  EXPECT_STREQ(fault_name(Fault::kBusOff), "bus_off");
  for (uint8_t code = 1; code < kFaultCount; ++code) {
    EXPECT_STRNE(fault_name(static_cast<Fault>(code)), "unknown") << int{code};
  }
}

}  // namespace
}  // namespace laprob::firmware
