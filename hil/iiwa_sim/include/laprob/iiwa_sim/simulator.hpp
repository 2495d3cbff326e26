#pragma once
/// @file
/// The robot side of FRI 1.x for an LBR iiwa 7 R800: sends FRIMonitoringMessages every send
/// period, takes FRICommandMessages, runs the session state machine, measures the connection
/// quality from the client's answers, moves a servo model of the arm, computes gravity torques,
/// and stops (STOP 1) on position or velocity limit violations. Impairment (loss, delay,
/// reordering, seeded) on both directions.
///
/// Time is the caller's: step(now_ns) drains the transport, integrates to now, and sends what is
/// due. Tests drive it in lockstep (no sleeps) over a MemoryPipe or real loopback sockets; the
/// laprob_iiwa_sim executable drives it from CLOCK_MONOTONIC.
///
/// Session state machine (the robot application's part is the calls open_session /
/// start_commanding / stop_commanding / close_session; the rest happens at each send instant):
///
///   IDLE --open_session--> MONITORING_WAIT <--quality >= GOOD / < GOOD--> MONITORING_READY
///   MONITORING_READY --commanding requested, safety NORMAL--> COMMANDING_WAIT
///   COMMANDING_WAIT --commanding_wait_cycles answers echoing the IPO position--> COMMANDING_ACTIVE
///   COMMANDING_* --quality < GOOD (abort, brake) or safety stop--> MONITORING_WAIT
///   COMMANDING_* --stop_commanding (brake)--> MONITORING_READY
///   any --close_session--> IDLE (one last IDLE message, then silence)
///
/// Safety stop (STOP 1, safetyState SAFETY_STOP_LEVEL_1): a command outside the position limits or
/// faster than qd_max (measured over the reflected sequence counters), or the measured arm outside
/// its limits or faster than qd_max * (1 + measured_speed_tolerance). The reference brakes at
/// brake_decel_rad_s2, drives go TRANSITIONING then OFF at rest; acknowledge_safety_stop() clears it.

#include <array>
#include <cstdint>
#include <vector>

#include "laprob/common/arms/description.hpp"
#include "laprob/common/iiwa7.hpp"
#include "laprob/fri/codec.hpp"
#include "laprob/fri/link_statistics.hpp"
#include "laprob/fri/messages.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/iiwa_sim/gravity.hpp"
#include "laprob/iiwa_sim/impairment.hpp"
#include "laprob/iiwa_sim/quality_meter.hpp"
#include "laprob/iiwa_sim/servo.hpp"

namespace laprob::iiwa_sim {

/// A start pose away from singularities and limits (rad).
iiwa7::Joints default_start_pose_rad();

/// Simulator settings.
struct Config {
  fri::Endpoint client{fri::kLoopbackAddress, 30200};  ///< where monitoring messages go
  int send_period_ms = 1;          ///< 1..10
  int receive_multiplier = 1;      ///< the client answers every n-th message (>= 1)
  iiwa7::Config arm;               ///< position and velocity limits (R800), of the first joint_count joints
  /// Joints of the arm (issue 9): 7 (the LBR), 6 (a 6-axis arm, with_arm): every JointValues
  /// carries this many; the slots beyond stay 0.
  int joint_count = iiwa7::kNumJoints;
  /// Measured / commanded torques include the gravity model (gravity.hpp: the iiwa 7 R800's links).
  /// False for another arm (with_arm): gravity is not modelled, measuredTorque carries the external
  /// torque only and commandedTorque is 0.
  bool gravity_modelled = true;
  ServoConfig servo;               ///< servo dynamics (servo.hpp)
  QualityConfig quality;           ///< quality thresholds
  GravityConfig gravity;           ///< link masses and payload
  ImpairmentConfig to_client;      ///< monitoring messages
  ImpairmentConfig from_client;    ///< command messages
  std::uint64_t seed = 1;          ///< of both impairments (and torque noise)
  iiwa7::Joints q_start_rad = default_start_pose_rad();  ///< initial arm position
  int commanding_wait_cycles = 10;     ///< echoing answers needed to go COMMANDING_ACTIVE
  double sync_tolerance_rad = 1e-6;    ///< echo within this of the IPO position counts
  double brake_decel_rad_s2 = 10.0;    ///< braking of a stop or an abort
  double command_speed_tolerance = 1e-6;   ///< relative, on commanded speed
  double measured_speed_tolerance = 0.01;  ///< relative, on the arm's speed
  double position_tolerance_rad = 1e-9;    ///< on positions
  double torque_noise_Nm = 0.0;        ///< measured torque noise, uniform +-
  bool auto_command = false;           ///< request commanding whenever MONITORING_READY
  bool seal_messages = false;          ///< append messageLength / messageChecksum
  fri::DecodeOptions decode;           ///< strictness on commands
  std::size_t record_capacity = 16384; ///< received commands kept (ring)
  std::int64_t timestamp_offset_ns = 0;    ///< added to now for monitorData.timestamp
};

/// The simulator for the arm a driving-mechanism description gives (config/arms/*.yaml, the
/// daemon's `mechanism:` section, issue 9): its joint count, position limits and speed limits
/// (each joint's servo is `base.servo`'s); the start pose base's when it has as many joints and
/// lies within the limits, else the description's home, else the middle of each range; gravity
/// modelled only when the DH table is the iiwa 7 R800's (gravity.hpp), else not (zero torques).
/// A serial description (6 or 7 joints) only: std::invalid_argument otherwise.
Config with_arm(Config base, const arms::Description& d);

/// Why the arm stopped.
enum class StopReason : std::uint8_t {
  kNone = 0,               ///< no stop
  kCommandPositionLimit,   ///< a command outside [q_min, q_max]
  kCommandVelocityLimit,   ///< a command step faster than qd_max
  kPositionLimit,          ///< the arm outside its limits
  kVelocityLimit,          ///< the arm faster than qd_max (1 + tolerance)
  kExternal,               ///< trigger_safety_stop(): the cabinet's e-stop or a safety controller
};
/// Short name ("command_velocity_limit", ...).
const char* to_string(StopReason reason) noexcept;

/// One received command message.
struct CommandRecord {
  std::int64_t arrival_ns = 0;           ///< after impairment
  std::uint32_t sequence = 0;            ///< client's sequenceCounter
  std::uint32_t reflected = 0;           ///< reflectedSequenceCounter
  fri::SessionState session = fri::SessionState::kIdle;  ///< session state at arrival
  bool has_position = false;             ///< commandData.jointPosition with joint_count values
  iiwa7::Joints q_rad = iiwa7::Joints::Zero();  ///< the position (if has_position)
};

/// Counters of the simulator.
struct SimStatistics {
  std::uint64_t monitoring_sent = 0;        ///< handed to the transport
  std::uint64_t monitoring_dropped = 0;     ///< lost by to_client impairment
  std::uint64_t send_failures = 0;          ///< transport refused
  std::uint64_t send_overruns = 0;          ///< send instants skipped (step called too late)
  std::uint64_t datagrams_received = 0;     ///< from the transport (and injected)
  std::uint64_t datagrams_dropped = 0;      ///< lost by from_client impairment
  fri::DecodeCounters decode;               ///< outcomes of decoding them
  std::uint64_t commands_accepted = 0;      ///< decoded, in order
  std::uint64_t commands_stale = 0;         ///< reflected counter not newer than the last one
  std::uint64_t commands_unmatched = 0;     ///< reflected counter not of a recent message
  std::uint64_t answer_slots = 0;           ///< slots closed
  std::uint64_t answers_in_time = 0;        ///< slots answered in time
  std::uint64_t answers_late = 0;           ///< answers after their slot's deadline
  std::uint64_t answers_missing = 0;        ///< slots closed without an answer in time
  fri::LatencyHistogram answer_latency;     ///< monitoring sent -> its answer arrived
  std::uint64_t safety_stops = 0;           ///< STOP 1 events
  std::uint64_t commanding_aborts = 0;      ///< commanding ended by quality < GOOD
  std::uint64_t commanding_starts = 0;      ///< entries into COMMANDING_ACTIVE
  std::uint64_t active_commands = 0;        ///< commands executed in COMMANDING_ACTIVE
  std::uint64_t commands_outside_limits = 0;  ///< of them outside [q_min, q_max]
  std::uint64_t commands_over_speed = 0;      ///< of them faster than qd_max
  double max_command_speed_ratio = 0.0;     ///< max over joints and commands of |qd| / qd_max
  double max_command_limit_excess_rad = 0.0;  ///< max distance outside the limits (0 = never)
  double max_measured_speed_ratio = 0.0;    ///< max |qd| / qd_max of the arm
  std::array<std::uint64_t, fri::kSessionStateCount> messages_per_state{};  ///< sent per state
};

/// The robot's state now.
struct SimState {
  fri::SessionState session = fri::SessionState::kIdle;   ///< session state
  fri::ConnectionQuality quality = fri::ConnectionQuality::kPoor;  ///< quality now
  fri::SafetyState safety = fri::SafetyState::kNormalOperation;    ///< safety state
  fri::DriveState drives = fri::DriveState::kActive;      ///< all drives
  StopReason stop_reason = StopReason::kNone;             ///< of the latest stop
  int stop_joint = -1;                                    ///< joint (0-based) that caused it
  iiwa7::Joints q_rad = iiwa7::Joints::Zero();            ///< measured position
  iiwa7::Joints qd_rad_s = iiwa7::Joints::Zero();         ///< measured velocity
  iiwa7::Joints ipo_rad = iiwa7::Joints::Zero();          ///< IPO position
  iiwa7::Joints commanded_rad = iiwa7::Joints::Zero();    ///< the command followed
  iiwa7::Joints torque_Nm = iiwa7::Joints::Zero();        ///< measured torque
  iiwa7::Joints external_torque_Nm = iiwa7::Joints::Zero();  ///< external torque input
  std::uint32_t sequence = 0;                             ///< last sequenceCounter sent
  double quality_share = 0.0;                             ///< share of answers in time
};

/// The simulator. Not copyable.
class Simulator {
 public:
  /// `transport` must outlive the simulator; time starts at start_ns (first send instant).
  Simulator(const Config& config, fri::DatagramTransport* transport, std::int64_t start_ns);
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Drains the transport, processes commands due, integrates to now_ns, checks the limits, sends
  /// the monitoring message of a send instant at or before now_ns, releases delayed datagrams.
  void step(std::int64_t now_ns) noexcept;

  /// Next send instant.
  std::int64_t next_send_ns() const noexcept { return next_send_ns_; }
  /// When step() next has something to do without new input: the next send instant or the
  /// release of a delayed datagram, whichever comes first.
  std::int64_t next_event_ns() const noexcept;

  /// IDLE -> MONITORING_WAIT (false in another state).
  bool open_session() noexcept;
  /// Requests commanding (latched until MONITORING_READY); false when the session is not open or
  /// a safety stop is latched.
  bool start_commanding() noexcept;
  /// Ends commanding (brake, hold): COMMANDING_* -> MONITORING_READY.
  void stop_commanding() noexcept;
  /// Any state -> IDLE after one last IDLE message.
  void close_session() noexcept;
  /// A STOP 1 from outside the session (an e-stop button, the safety controller): brake, drives off
  /// at rest, safetyState SAFETY_STOP_LEVEL_1 (StopReason::kExternal), as a limit violation does.
  void trigger_safety_stop() noexcept { safety_stop(StopReason::kExternal, -1); }
  /// Clears a latched safety stop once the arm is at rest (true when cleared).
  bool acknowledge_safety_stop() noexcept;
  /// Replaces the impairment of both directions from now on (their generators restart from the
  /// configured seed).
  void set_impairment(const ImpairmentConfig& to_client, const ImpairmentConfig& from_client) noexcept;
  /// External joint torques from now on, Nm (added to the measured torques).
  void set_external_torque(const iiwa7::Joints& tau_Nm) noexcept { tau_ext_ = tau_Nm; }
  /// Handles a datagram as if it had arrived now from the client, bypassing transport and
  /// impairment (tests inject raw commands past the client's guard with it).
  void inject_datagram(const std::uint8_t* data, std::size_t size, std::int64_t now_ns) noexcept;

  /// State now.
  const SimState& state() const noexcept { return state_; }
  /// Counters.
  const SimStatistics& statistics() const noexcept { return stats_; }
  /// Received commands retained (<= record_capacity).
  std::size_t record_count() const noexcept;
  /// The i-th oldest retained command.
  const CommandRecord& record(std::size_t i) const noexcept;
  /// The last monitoring message built.
  const fri::MonitoringMessage& last_message() const noexcept { return message_; }
  /// Configuration.
  const Config& config() const noexcept { return config_; }
  /// The servo (measured and reference state).
  const ServoPlant& plant() const noexcept { return plant_; }

 private:
  struct Slot {
    std::uint32_t first = 0;
    std::uint32_t last = 0;
    std::int64_t deadline_ns = 0;
    bool closed_for_messages = false;  // all its messages sent
    bool answered = false;
    bool finalized = false;
  };

  double period_s() const noexcept;
  std::int64_t period_ns() const noexcept;
  void handle_datagram(const std::uint8_t* data, std::size_t size, std::int64_t arrival_ns) noexcept;
  void handle_command(std::int64_t arrival_ns) noexcept;
  void note_answer(std::uint32_t reflected, std::int64_t arrival_ns) noexcept;
  void finalize_slots(std::int64_t now_ns) noexcept;
  void update_session(std::int64_t now_ns) noexcept;
  void safety_stop(StopReason reason, int joint) noexcept;
  void abort_commanding() noexcept;
  void check_arm_limits() noexcept;
  void send_monitoring(std::int64_t send_ns, std::int64_t now_ns) noexcept;
  void build_message(std::int64_t send_ns) noexcept;
  void update_state() noexcept;
  void reset_session_tracking() noexcept;

  Config config_;
  fri::DatagramTransport* transport_;
  ServoPlant plant_;
  QualityMeter quality_;
  Impairment to_client_;
  Impairment from_client_;
  DelayQueue outbound_;
  DelayQueue inbound_;
  SplitMix64 noise_rng_;

  SimState state_;
  SimStatistics stats_;
  fri::MonitoringMessage message_;
  fri::CommandMessage command_;
  std::uint8_t buffer_[fri::kMaxDatagramBytes + 1] = {};

  std::int64_t next_send_ns_;
  std::uint32_t sequence_ = 0;
  bool session_open_ = false;
  bool send_final_idle_ = false;
  bool commanding_requested_ = false;
  int sync_count_ = 0;
  bool have_last_command_ = false;
  std::uint32_t last_command_reflected_ = 0;
  std::uint32_t last_reflected_sequence_ = 0;  // client's sequenceCounter of the last command
  iiwa7::Joints last_command_rad_ = iiwa7::Joints::Zero();
  iiwa7::Joints hold_rad_ = iiwa7::Joints::Zero();     // IPO while not commanding
  iiwa7::Joints ipo_active_rad_ = iiwa7::Joints::Zero();  // IPO while commanding
  iiwa7::Joints tau_ext_ = iiwa7::Joints::Zero();
  std::uint64_t messages_in_session_ = 0;

  static constexpr std::size_t kSlots = 64;
  std::array<Slot, kSlots> slots_{};
  std::uint64_t slot_count_ = 0;  // slots opened
  static constexpr std::size_t kSendTimes = 256;
  std::array<std::int64_t, kSendTimes> send_times_{};
  std::array<std::uint32_t, kSendTimes> send_seqs_{};

  std::vector<CommandRecord> records_;
  std::size_t record_head_ = 0;
  std::size_t record_size_ = 0;
};

}  // namespace laprob::iiwa_sim
