#pragma once
/// @file The whole robot in lockstep (simulated time, no sleeps, deterministic): the iiwa simulator
/// on a MemoryPipe, the wrist node (the real firmware on the simulated board and plant) on an
/// in-process local: bus, the daemon Core between them, and a master: the scripted operator
/// (host/teleop) or any MasterSource, feeding master samples directly (no UDP) and seeing the
/// daemon's previous output.
///
/// One cycle() = 1 ms, in this order:
///   arm simulator step to now (its monitoring message carries the joints measured at now)
///   master reading for now (operator / source, from the previous cycle's output)
///   Core::update(now)
///   10 wrist firmware ticks (the first one runs the firmware's 1 kHz step, which measures the
///   wrist pose from the encoders sampled at now)
/// so after cycle() the arm's measured joints (sim().state().q_rad) and the wrist's measured pose
/// (node().output().measured_pose) are samples of the same instant `now` (Truth): what the
/// experiments call executed.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "laprob/can/transport.hpp"
#include "laprob/daemon/config.hpp"
#include "laprob/daemon/core.hpp"
#include "laprob/fri/transport.hpp"
#include "laprob/iiwa_sim/simulator.hpp"
#include "laprob/teleop/scripted_operator.hpp"
#include "laprob/wrist_node/wrist_node.hpp"

namespace laprob::experiments {

/// The simulator's settings for the rig: the client on the MemoryPipe's end a, commanding on.
iiwa_sim::Config default_arm_sim_config();

/// The arm simulator for the daemon configuration's driving mechanism (issue 9): `arm` as given
/// without a `mechanism:` section (the iiwa closed form), else iiwa_sim::with_arm(arm, mechanism):
/// the simulated arm has the daemon's joints, limits and speeds. The rig applies it.
iiwa_sim::Config arm_sim_for(const daemon::Config& config, const iiwa_sim::Config& arm);

/// A master other than the scripted operator: one reading per cycle.
class MasterSource {
 public:
  virtual ~MasterSource() = default;
  /// The reading for time t_s (seconds since the source was attached), seeing the daemon's output
  /// of the previous cycle (nullptr before the first one).
  virtual teleop::MasterReading update(double t_s, const daemon::Output* previous) = 0;
  /// Whether the source has nothing more to do.
  virtual bool finished() const = 0;
};

/// Where the rig's two CAN endpoints come from (fault campaigns, real SocketCAN). The defaults: a
/// fresh in-process local: bus, each endpoint used as opened.
struct RigBus {
  std::string spec;  ///< can::open spec of both endpoints; empty: "local:" + a name unique to the rig
  /// Applied to each endpoint once opened (host: the daemon's, else the wrist node's); may return a
  /// decorator that owns it. Empty: used as opened.
  std::function<std::unique_ptr<can::Transport>(std::unique_ptr<can::Transport> endpoint, bool host)> wrap;
};

/// What was measured at the end of a cycle, at one instant (file comment).
struct Truth {
  std::int64_t t_ns = 0;                           ///< the instant (the cycle's now)
  iiwa7::Joints arm_q_rad = iiwa7::Joints::Zero();  ///< the arm's measured joints
  wrist::Task<double> wrist{};                     ///< the wrist's measured bend and thrust
  bool wrist_valid = false;                        ///< the firmware's forward kinematics converged
};

/// The rig.
class LockstepRig {
 public:
  static constexpr std::int64_t kCycleNs = 1000000;

  /// Throws std::runtime_error when the in-process bus cannot be opened, std::invalid_argument on
  /// an unusable daemon configuration.
  explicit LockstepRig(const daemon::Config& config, const iiwa_sim::Config& arm = default_arm_sim_config(),
                       const wrist_node::NodeOptions& wrist = wrist_node::NodeOptions{}, RigBus bus = RigBus{});
  LockstepRig(const LockstepRig&) = delete;
  LockstepRig& operator=(const LockstepRig&) = delete;
  virtual ~LockstepRig() = default;

  /// One 1 ms cycle.
  const daemon::Output& cycle(daemon::Request request = daemon::Request::kNone);

  /// Cycles until done() or max_ms; true if done() became true.
  template <class Done>
  bool run_until(Done done, int max_ms) {
    for (int k = 0; k < max_ms; ++k) {
      if (done()) return true;
      cycle();
    }
    return done();
  }
  void run_ms(int ms) {
    for (int k = 0; k < ms; ++k) cycle();
  }

  /// Enables and runs to kReady (false after max_ms).
  bool bring_up(int max_ms = 30000);

  /// Starts the scripted operator now (replaces a master source).
  void start_operator(std::uint64_t seed = 1, teleop::Script script = teleop::default_script());
  /// Attaches `source` now (replaces the operator); it must outlive its use; nullptr detaches.
  void set_master_source(MasterSource* source);

  bool has_event(const std::string& text) const;

  /// Destroys the daemon core, as if the daemon were killed: nothing more is sent on its links,
  /// cycles go on without it (out() keeps the last output). core() must not be used until
  /// restart_core().
  void kill_core();
  /// A new core on the same transports, as a restarted daemon: what the old one left queued on
  /// them is discarded first (a new process opens new sockets).
  void restart_core(const daemon::Config& config);
  /// False between kill_core() and restart_core().
  bool core_alive() const { return core_ != nullptr; }

  daemon::Core& core() { return *core_; }
  const daemon::Core& core() const { return *core_; }
  iiwa_sim::Simulator& sim() { return sim_; }
  wrist_node::WristNode& node() { return node_; }
  teleop::ScriptedOperator* op() { return op_.get(); }
  const teleop::OperatorOutput& op_out() const { return op_out_; }
  /// The reading given to the core in the last cycle (operator or source).
  const std::optional<teleop::MasterSample>& master_sample() const { return sample_; }
  const daemon::Output& out() const { return out_; }
  daemon::Result result() const { return result_; }
  const std::vector<lcmt_event>& events() const { return events_; }
  std::int64_t now() const { return now_; }
  /// The measured arm joints and wrist pose of the last cycle's instant.
  const Truth& truth() const { return truth_; }
  void set_node_running(bool r) { node_running_ = r; }
  void set_arm_running(bool r) { arm_running_ = r; }
  void set_master_running(bool r) { master_running_ = r; }
  /// Replaces the direct master sample: called every cycle after the operator (its output, nullptr
  /// without one) to set in.master / in.master_fresh, e.g. through datagrams and a MasterReceiver.
  using MasterPath = std::function<void(const teleop::OperatorOutput* op_out, std::int64_t now_ns, daemon::Input& in)>;
  void set_master_path(MasterPath path) { master_path_ = std::move(path); }

 private:
  std::int64_t now_ = 5'000'000'000;
  std::string spec_;
  std::unique_ptr<can::Transport> node_bus_;
  std::unique_ptr<can::Transport> host_bus_;
  wrist_node::WristNode node_;
  fri::MemoryPipe pipe_;
  iiwa_sim::Simulator sim_;
  std::unique_ptr<daemon::Core> core_;
  std::unique_ptr<teleop::ScriptedOperator> op_;
  teleop::OperatorOutput op_out_;
  MasterSource* source_ = nullptr;
  std::int64_t op_start_ns_ = 0;
  std::optional<teleop::MasterSample> sample_;
  std::uint32_t sequence_ = 0;
  daemon::Output out_;
  bool have_out_ = false;
  daemon::Result result_ = daemon::Result::kOk;
  std::vector<lcmt_event> events_;
  Truth truth_;
  bool node_running_ = true;
  bool arm_running_ = true;
  bool master_running_ = true;
  MasterPath master_path_;
};

}  // namespace laprob::experiments
