#pragma once
/// @file The daemon's control step: `Result Core::update(const Input&, Output&)`, once per 1 ms
/// cycle, on the caller's clock (the real-time shell: CLOCK_MONOTONIC; tests: simulated time).
///
/// One cycle, one ordered path:
///   sense     FRI receive (newest monitoring message, link events); wrist link events and node
///             state (received by the previous cycle's link update); the master sample (Input)
///   check     faults (arm link lost / safety stop, wrist node lost / fault / restart) -> kFault
///   mode      the state machine (state.hpp), every transition logged as an lcmt_event
///   estimate  measured tip = FK(measured arm joints, measured wrist), RCM error, tip wrench
///   control   teleop Pipeline -> tip target -> exact::solve (or the VLRI closed form) ->
///             exact::end_effector_pose -> the driving mechanism (arms::Mechanism::solve: the
///             iiwa closed form by default, or the configured one, arm_config.hpp)
///   actuate   FRI answer (guarded joint targets, or hold) ; wrist setpoint + mode commands, link update
///   report    lcmt_robot_state / wrench / master / link stats and the status for the console
///
/// The core owns the FRI client and the wrist link on the transports it is given (UDP / local or
/// SocketCAN in the daemon; MemoryPipe / in-process local bus in lockstep tests). No sleeps, no
/// clocks, no logging: events come out in Output::events.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "laprob/common/arms/any_mechanism.hpp"
#include "laprob/common/exact_instrument.hpp"
#include "laprob/common/iiwa7.hpp"
#include "laprob/common/vlri.hpp"
#include "laprob/daemon/config.hpp"
#include "laprob/daemon/response_compensation.hpp"
#include "laprob/daemon/state.hpp"
#include "laprob/fri/client.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/teleop/pipeline.hpp"
#include "laprob/teleop/wire.hpp"
#include "laprob/telemetry/lcmtypes.hpp"
#include "laprob/protocol/transmitter.hpp"
#include "laprob/wrist_link/home_enable.hpp"
#include "laprob/wrist_link/wrist_link.hpp"

namespace laprob::daemon {

/// One cycle's input.
struct Input {
  std::int64_t now_ns = 0;                    ///< monotonic time of this cycle
  std::optional<teleop::MasterSample> master; ///< newest accepted master sample (rx_time_s on now_ns's clock, s)
  bool master_fresh = false;                  ///< a new sample arrived this cycle
  Request request = Request::kNone;           ///< operator / shell request
};

/// One cycle's output: what was done and everything the shell publishes.
struct Output {
  DaemonState state = DaemonState::kDisabled;
  Fault fault = Fault::kNone;
  teleop::Output teleop;                 ///< the pipeline's output
  bool arm_commanded = false;            ///< a joint target went to the FRI client this cycle
  iiwa7::Joints arm_q_cmd_rad = iiwa7::Joints::Zero();  ///< 7 slots; a 6-axis mechanism's 7th is 0
  protocol::Setpoint<double> wrist_cmd{};  ///< setpoint streamed this cycle
  double tip_error_m = 0.0;              ///< |commanded tip - FK(measured)| (valid while following)
  double tip_model_error_m = 0.0;        ///< |target - exact FK(commanded joints)|: the IK's own error
  double rcm_error_m = 0.0;              ///< trocar to shaft line, FK of measured arm joints
  bool measured_valid = false;           ///< measured arm joints known
  lcmt_robot_state robot_state;
  lcmt_wrench_estimate wrench;
  lcmt_master_state master;
  lcmt_link_stats link_stats;
  std::vector<lcmt_event> events;        ///< this cycle's events (transitions, faults, notices)
  teleop::wire::StatusPacket status;     ///< for the console (MasterReceiver::send_status)
  bool safe = false;                     ///< arm not commanding motion and wrist not enabled (shutdown done)
};

/// Why a cycle did not do everything it should.
enum class Result : std::uint8_t {
  kOk = 0,
  kHeld = 1,               ///< the IK refused the target (or the wrist setpoint was refused): held
  kTimeWentBackwards = 2,  ///< Input::now_ns below the previous cycle's: nothing done
};
const char* to_string(Result r);

/// Counters since start.
struct CoreStats {
  std::uint64_t cycles = 0;
  std::uint64_t following_cycles = 0;
  std::uint64_t ik_refused = 0;        ///< cycles whose target the instrument or arm IK refused
  std::uint64_t wrist_refused = 0;     ///< setpoints the wrist guard refused
  std::uint64_t newton_iterations = 0; ///< exact IK Newton steps, total
  std::uint64_t mechanism_iterations = 0; ///< driving-mechanism IK iterations, total (DLS; closed form 0)
  std::uint64_t events = 0;
};

/// The daemon core.
class Core {
 public:
  /// `arm` and `wrist` must outlive the core. Throws std::invalid_argument on an unusable config.
  Core(const Config& config, fri::DatagramTransport& arm, can::Transport& wrist);
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;

  /// One cycle.
  Result update(const Input& in, Output& out);

  DaemonState state() const { return state_; }
  Fault fault() const { return fault_; }
  const CoreStats& stats() const { return stats_; }
  const Config& config() const { return config_; }
  const fri::Client& fri_client() const { return fri_; }
  const wrist_link::WristLink& wrist_link() const { return link_; }
  const wrist_link::HomeThenEnable& home_enable() const { return home_; }
  const ResponseCompensation& response_compensation() const { return compensation_; }
  /// The driving mechanism (issue 9): every flange/shaft <-> joints question goes through it.
  const arms::Mechanism& mechanism() const { return mechanism_; }
  /// The instrument's home tip pose (trocar frame).
  const Eigen::Isometry3d& home_tip() const { return home_tip_; }
  /// Measured tip pose from FK of measured arm joints and measured (else commanded) wrist.
  Eigen::Isometry3d measured_tip(const iiwa7::Joints& q, const wrist::Task<double>& x) const;

 private:
  void transition(DaemonState to, const char* reason, Output& out);
  void raise_fault(Fault f, const std::string& reason, Output& out);
  void event(std::int8_t kind, std::int8_t severity, const char* source, const std::string& reason, Output& out);
  void check_faults(Output& out);
  void handle_request(Request r, Output& out);
  void run_state_machine(Output& out);
  bool start_approach(Output& out);
  bool control(const Input& in, Output& out);
  void actuate(Output& out);
  void report(const Input& in, Output& out);
  bool arm_at_rest() const;

  Config config_;
  arms::AnyMechanism mechanism_;  ///< the driving mechanism (issue 9), built from config_
  fri::Client fri_;
  wrist_link::WristLink link_;
  wrist_link::HomeThenEnable home_;
  teleop::Pipeline pipeline_;

  DaemonState state_ = DaemonState::kDisabled;
  Fault fault_ = Fault::kNone;
  std::uint64_t fault_bits_ = 0;
  std::int64_t now_ns_ = 0;
  std::int64_t state_since_ns_ = 0;
  bool have_time_ = false;
  std::int64_t event_seq_ = 0;

  // Measured.
  bool have_q_meas_ = false;
  iiwa7::Joints q_meas_ = iiwa7::Joints::Zero();
  std::int64_t q_meas_ns_ = 0;
  double qd_meas_max_rad_s_ = 0.0;
  iiwa7::Joints tau_ext_ = iiwa7::Joints::Zero();
  bool have_tau_ext_ = false;
  wrist::Task<double> x_meas_{};
  double grip_meas_ = 0.0;
  Eigen::Isometry3d tip_meas_ = Eigen::Isometry3d::Identity();

  // Commanded.
  bool have_q_cmd_ = false;
  iiwa7::Joints q_cmd_ = iiwa7::Joints::Zero();
  double arm_angle_cmd_ = 0.0;
  protocol::Setpoint<double> wrist_sp_{};
  Eigen::Isometry3d tip_target_ = Eigen::Isometry3d::Identity();
  bool have_tip_target_ = false;
  std::optional<exact::Solution> exact_prev_;
  std::optional<vlri::Joints> vlri_prev_;
  exact::Joints inst_cmd_{};
  int ik_failures_in_row_ = 0;
  bool ik_refusal_reported_ = false;

  // Approach (arm to the instrument's home pose).
  Eigen::Isometry3d home_tip_ = Eigen::Isometry3d::Identity();
  exact::Solution home_solution_;
  iiwa7::Joints approach_from_ = iiwa7::Joints::Zero();
  iiwa7::Joints approach_to_ = iiwa7::Joints::Zero();
  std::int64_t approach_start_ns_ = 0;
  double approach_duration_s_ = 0.0;
  bool approach_active_ = false;
  bool approach_done_ = false;

  bool watchdog_written_ = false;
  // response_compensation (issue 7): arm and wrist commands through each other's response model.
  ResponseCompensation compensation_;
  bool compensation_active_ = false;  ///< filters running (reset on entering ready/following)
  // end response_compensation
  CoreStats stats_;
};

}  // namespace laprob::daemon
