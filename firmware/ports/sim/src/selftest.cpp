#include "laprob/firmware_sim/selftest.hpp"

#include <cmath>
#include <new>

#include "laprob/firmware/runner.hpp"
#include "laprob/firmware_sim/sim_board.hpp"
#include "laprob/protocol/codec.hpp"
#include "laprob/protocol/messages.hpp"
#include "laprob/protocol/receiver.hpp"
#include "laprob/protocol/transmitter.hpp"

namespace laprob::firmware::sim {
namespace {

namespace p = laprob::protocol;

constexpr float kRadToDeg = 57.29578f;

void add(SelftestReport& r, const char* name, float value, float limit) {
  if (r.count >= SelftestReport::kMaxChecks) return;
  SelftestCheck& c = r.checks[r.count++];
  c.name = name;
  c.value = value;
  c.limit = limit;
  c.pass = std::isfinite(value) && value <= limit;
}

/// The whole firmware (runner: CAN adapter + controller) on the simulated board, and a host that
/// speaks the protocol through the same bus: what the Cortex-M4F image runs, minus the hardware.
class Rig {
 public:
  Rig() : board_(default_plant_config()), runner_(board_, default_controller_config(), CanInterfaceConfig{}) {}

  /// One 10 kHz tick; the host decodes what the node sent.
  void tick() {
    runner_.tick();
    board_.advance();
    CanFrame f;
    while (board_.host_receive(f)) {
      const p::RxResult r = host_rx_.receive(f);
      if (!r.accepted()) {
        ++host_rejected_;
      } else if (r.msg == p::MsgId::kHeartbeat) {
        p::unpack(f, heartbeat_);
      }
    }
  }
  void send(const CanFrame& f) { board_.host_send(f); }
  template <typename M>
  CanFrame encode(const M& m) {
    CanFrame f;
    host_tx_.encode(m, f);
    return f;
  }
  void command(p::Command c) {
    p::ModeCommand mc;
    mc.command = c;
    send(encode(mc));
  }
  /// `ticks` ticks with a 1 kHz setpoint stream.
  void stream(uint32_t ticks, const TaskPose& pose) {
    p::Setpoint<float> sp;
    sp.pitch_rad = pose.w_x_rad;
    sp.yaw_rad = pose.w_y_rad;
    sp.thrust_m = pose.thrust_m;
    for (uint32_t k = 0; k < ticks; ++k) {
      if (k % 10u == 0u) send(encode(sp));
      tick();
    }
  }
  const ControllerOutput& out() const { return runner_.output(); }

  SimBoard board_;
  FirmwareRunner<SimBoard> runner_;
  p::Transmitter host_tx_{p::Role::kHost, p::kDefaultNodeId};
  p::Receiver host_rx_{p::Role::kHost, p::kDefaultNodeId};
  p::Heartbeat heartbeat_;
  uint32_t host_rejected_ = 0;
};

float norm_error(const Vec3& a, const Vec3& b) {
  const float dx = a.x - b.x;
  const float dy = a.y - b.y;
  const float dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

bool run_selftest(SelftestReport& out) {
  out = SelftestReport{};
  // The rig (board + firmware + host, ~3 KiB) lives in static storage, built afresh on every
  // call, so that the scenario fits the Cortex-M4F image's 4 KiB stack. Not re-entrant.
  alignas(Rig) static unsigned char storage[sizeof(Rig)];
  Rig& rig = *new (storage) Rig();
  const TaskPose home = rig.runner_.controller().config().homing.home_pose;

  // 1. Boot: the first valid sample leaves kBoot for kDisabled.
  for (int k = 0; k < 10; ++k) rig.tick();
  add(out, "boot_not_disabled", rig.out().mode == Mode::kDisabled ? 0.0f : 1.0f, 0.0f);

  // 2. Homing over CAN: creep to the stops, reference, move home, back to kDisabled (homed).
  rig.command(p::Command::kHome);
  uint32_t homing_ticks = 0;
  do {
    rig.stream(10, home);
    homing_ticks += 10;
  } while (rig.out().mode == Mode::kHoming && homing_ticks < 80000u);
  add(out, "homing_time_s", static_cast<float>(homing_ticks) * 1.0e-4f, 5.0f);
  add(out, "homing_not_homed", rig.out().homed && rig.out().mode == Mode::kDisabled ? 0.0f : 1.0f, 0.0f);
  float ref_err = 0.0f;
  for (std::size_t m = 0; m < kMotorCount; ++m) {
    const float e = std::fabs(rig.out().position_m[m] - rig.board_.plant().state().position_m[m]);
    if (e > ref_err) ref_err = e;
  }
  add(out, "homing_reference_error_um", ref_err * 1.0e6f, 30.0f);

  // 3. Enable and hold home.
  rig.command(p::Command::kEnable);
  rig.stream(2000, home);
  add(out, "enable_not_enabled", rig.out().mode == Mode::kEnabled ? 0.0f : 1.0f, 0.0f);

  // 4. Pitch step of 20 deg (pitch = bend coordinate w_x, the protocol's Setpoint.Pitch), 0.4 s.
  TaskPose bent = home;
  bent.w_x_rad = 20.0f / kRadToDeg;
  float peak_rad = 0.0f;
  for (int k = 0; k < 400; ++k) {
    rig.stream(10, bent);
    if (rig.out().measured_pose.w_x_rad > peak_rad) peak_rad = rig.out().measured_pose.w_x_rad;
  }
  add(out, "pitch_step_error_deg", std::fabs(rig.out().measured_pose.w_x_rad - bent.w_x_rad) * kRadToDeg, 0.2f);
  add(out, "pitch_step_overshoot_deg", (peak_rad - bent.w_x_rad) * kRadToDeg, 1.0f);

  // 5. A 2 N tip force (x) held by the environment: the estimate after 0.3 s.
  Vec3 force;
  force.x = 2.0f;
  rig.board_.plant().disturbance().tip_force_N = force;
  rig.stream(3000, bent);
  const float force_err = rig.out().tip_force_valid ? norm_error(rig.out().tip_force_N, force) : 1.0e9f;
  add(out, "tip_force_error_pct_of_2N", force_err / 2.0f * 100.0f, 10.0f);
  rig.board_.plant().disturbance().tip_force_N = Vec3{};
  rig.stream(1000, bent);

  // 6. Corrupted setpoints (one bit flipped, commanding 40 deg) between good ones: rejected,
  //    counted, no motion.
  const uint32_t rejected_before = rig.runner_.can().stats().rejected;
  const MotorArray before = rig.board_.plant().state().position_m;
  TaskPose wild = home;
  wild.w_x_rad = 40.0f / kRadToDeg;
  p::Setpoint<float> wild_sp;
  wild_sp.pitch_rad = wild.w_x_rad;
  wild_sp.thrust_m = wild.thrust_m;
  for (int k = 0; k < 20; ++k) {
    CanFrame bad = rig.encode(wild_sp);
    bad.data[3] ^= 0x04;
    rig.send(bad);
    rig.stream(10, bent);
  }
  float moved_um = 0.0f;
  for (std::size_t m = 0; m < kMotorCount; ++m) {
    const float d = std::fabs(rig.board_.plant().state().position_m[m] - before[m]) * 1.0e6f;
    if (d > moved_um) moved_um = d;
  }
  add(out, "corrupt_frames_not_rejected",
      20.0f - static_cast<float>(rig.runner_.can().stats().rejected - rejected_before), 0.0f);
  add(out, "corrupt_frames_motion_um", moved_um, 5.0f);

  // 7. Command loss: the watchdog (10 ms) must put the drive in the safe state in time.
  uint32_t trip_ticks = 0;
  const bool tripped_before = rig.out().mode != Mode::kEnabled;
  while (trip_ticks < 1000 && rig.board_.drive().enable) {
    rig.tick();
    ++trip_ticks;
  }
  for (int k = 0; k < 200; ++k) rig.tick();  // let a heartbeat report it
  const bool timeout_latched = rig.out().faults.has(Fault::kCommandTimeout) && rig.out().mode == Mode::kFault &&
                               rig.heartbeat_.state == p::WristState::kFault &&
                               rig.heartbeat_.fault_code == p::FaultCode::kCommandTimeout;
  add(out, "watchdog_trip_ms", tripped_before ? 1.0e9f : static_cast<float>(trip_ticks) * 0.1f, 10.1f);
  add(out, "watchdog_not_latched_reported", timeout_latched ? 0.0f : 1.0f, 0.0f);
  float max_current = 0.0f;
  for (std::size_t m = 0; m < kMotorCount; ++m) {
    const float i = std::fabs(rig.board_.drive().current_A[m]);
    if (i > max_current) max_current = i;
  }
  add(out, "safe_state_current_A", max_current, 0.0f);
  add(out, "node_frames_rejected_by_host", static_cast<float>(rig.host_rejected_), 0.0f);

  out.ticks = rig.out().tick + 1u;
  out.final_fault_mask = rig.out().faults.mask;
  out.final_mode = static_cast<uint8_t>(rig.out().mode);
  bool pass = out.count > 0;
  for (uint8_t i = 0; i < out.count; ++i) pass = pass && out.checks[i].pass;
  out.pass = pass;
  rig.~Rig();
  return pass;
}

}  // namespace laprob::firmware::sim
