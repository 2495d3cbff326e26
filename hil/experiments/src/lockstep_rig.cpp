#include "laprob/experiments/lockstep_rig.hpp"

#include <unistd.h>

#include <stdexcept>
#include <utility>

namespace laprob::experiments {
namespace {

std::string unique_bus_name() {
  static std::atomic<unsigned> counter{0};
  return "lockstep-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
}

std::unique_ptr<can::Transport> open_bus(const std::string& spec, const RigBus& bus, bool host) {
  can::OpenResult r = can::open(spec);
  if (!r) throw std::runtime_error("lockstep rig: cannot open " + spec + ": " + r.error);
  if (!bus.wrap) return std::move(r.transport);
  std::unique_ptr<can::Transport> wrapped = bus.wrap(std::move(r.transport), host);
  if (!wrapped) throw std::runtime_error("lockstep rig: the bus wrapper returned no transport for " + spec);
  return wrapped;
}

}  // namespace

iiwa_sim::Config default_arm_sim_config() {
  iiwa_sim::Config c;
  c.client = fri::Endpoint{fri::kLoopbackAddress, 30200};  // MemoryPipe end a
  c.auto_command = true;
  return c;
}

iiwa_sim::Config arm_sim_for(const daemon::Config& config, const iiwa_sim::Config& arm) {
  return config.mechanism ? iiwa_sim::with_arm(arm, *config.mechanism) : arm;
}

LockstepRig::LockstepRig(const daemon::Config& config, const iiwa_sim::Config& arm,
                         const wrist_node::NodeOptions& wrist, RigBus bus)
    : spec_(bus.spec.empty() ? "local:" + unique_bus_name() : bus.spec),
      node_bus_(open_bus(spec_, bus, false)),
      host_bus_(open_bus(spec_, bus, true)),
      node_(*node_bus_, wrist),
      sim_(arm_sim_for(config, arm), &pipe_.b(), now_),
      core_(std::make_unique<daemon::Core>(config, pipe_.a(), *host_bus_)) {
  sim_.open_session();
}

void LockstepRig::kill_core() { core_.reset(); }

void LockstepRig::restart_core(const daemon::Config& config) {
  core_.reset();
  std::uint8_t buffer[2048];
  std::size_t size = 0;
  fri::Endpoint from;
  while (pipe_.a().receive(buffer, sizeof buffer, &size, &from) == fri::ReceiveStatus::kDatagram) {
  }
  for (can::Received rx; host_bus_->receive(rx) != can::RxStatus::kWouldBlock;) {
  }
  core_ = std::make_unique<daemon::Core>(config, pipe_.a(), *host_bus_);
}

const daemon::Output& LockstepRig::cycle(daemon::Request request) {
  if (arm_running_) sim_.step(now_);
  const double t_s = static_cast<double>(now_ - op_start_ns_) * 1e-9;
  std::optional<teleop::MasterReading> reading;
  if (op_) {
    teleop::OperatorInput oi;
    oi.t_s = t_s;
    if (have_out_) {
      teleop::Observation o;
      o.t_s = oi.t_s;
      o.state = static_cast<teleop::TeleopState>(out_.status.state);
      o.T_trocar_tool = Eigen::Isometry3d::Identity();
      o.T_trocar_tool.translation() = out_.status.p_trocar_tool_m;
      o.T_trocar_tool.linear() = out_.status.q_trocar_tool.toRotationMatrix();
      o.misalignment_rad = out_.status.misalignment_rad;
      o.misalignment_rotvec_master_rad = out_.status.misalignment_rotvec_master_rad;
      oi.observation = o;
    }
    op_->update(oi, op_out_);
    reading = op_out_.reading;
  } else if (source_) {
    reading = source_->update(t_s, have_out_ ? &out_ : nullptr);
  }
  if (reading && master_running_) {
    teleop::MasterSample s;
    s.reading = *reading;
    s.sequence = sequence_++;
    s.sender_time_ns = static_cast<std::uint64_t>(now_);
    s.rx_time_s = static_cast<double>(now_) * 1e-9;
    sample_ = s;
  }
  daemon::Input in;
  in.now_ns = now_;
  in.master = sample_;
  in.master_fresh = master_running_ && reading.has_value();
  in.request = request;
  if (master_path_) master_path_(op_ ? &op_out_ : nullptr, now_, in);
  if (core_) {
    result_ = core_->update(in, out_);
    have_out_ = true;
    for (const lcmt_event& e : out_.events) events_.push_back(e);
  }
  if (node_running_) node_.run(10);
  truth_.t_ns = now_;
  truth_.arm_q_rad = sim_.state().q_rad;
  const firmware::ControllerOutput& fo = node_.output();
  truth_.wrist_valid = fo.measured_pose_valid;
  truth_.wrist = {static_cast<double>(fo.measured_pose.w_x_rad), static_cast<double>(fo.measured_pose.w_y_rad),
                  static_cast<double>(fo.measured_pose.thrust_m)};
  now_ += kCycleNs;
  return out_;
}

bool LockstepRig::bring_up(int max_ms) {
  cycle(daemon::Request::kEnable);
  return run_until([&] { return core_->state() == daemon::DaemonState::kReady; }, max_ms);
}

void LockstepRig::start_operator(std::uint64_t seed, teleop::Script script) {
  teleop::OperatorConfig oc;
  oc.seed = seed;
  op_ = std::make_unique<teleop::ScriptedOperator>(oc, std::move(script));
  source_ = nullptr;
  op_start_ns_ = now_;
}

void LockstepRig::set_master_source(MasterSource* source) {
  op_.reset();
  source_ = source;
  op_start_ns_ = now_;
}

bool LockstepRig::has_event(const std::string& text) const {
  for (const lcmt_event& e : events_) {
    if (e.reason.find(text) != std::string::npos) return true;
  }
  return false;
}

}  // namespace laprob::experiments
