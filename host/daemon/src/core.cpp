#include "laprob/daemon/core.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "laprob/common/rcm_chain.hpp"
#include "laprob/daemon/kinematics.hpp"
#include "laprob/daemon/mechanism.hpp"
#include "laprob/protocol/parameters.hpp"
#include "laprob/wrist_link/frame_convert.hpp"

namespace laprob::daemon {
namespace {

constexpr double kNsToS = 1e-9;

double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
}

void put_quat(const Eigen::Matrix3d& R, double out[4]) {
  const Eigen::Quaterniond q(R);
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

void put_vec(const Eigen::Vector3d& v, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

std::int64_t utime(std::int64_t ns) { return ns / 1000; }

// The FRI arm's joint slots (7; a 6-axis arm leaves the last at 0) as the mechanism's joint vector
// (build_mechanism: 6 or 7 joints) and back.
arms::Joints to_mechanism(const arms::Mechanism& m, const iiwa7::Joints& q) {
  return arms::Joints(q.head(m.joint_count()));
}
iiwa7::Joints to_fri(const arms::Joints& q) {
  iiwa7::Joints j = iiwa7::Joints::Zero();
  for (int i = 0; i < std::min<int>(iiwa7::kNumJoints, static_cast<int>(q.size())); ++i) j[i] = q[i];
  return j;
}

// Why the mechanism refused: the closed form's own reason (as before issue 9), else the generic
// status with the solver's figures.
std::string refusal(const arms::Mechanism& m, const arms::Result& r) {
  if (m.kind() == arms::Kind::kIiwa7ClosedForm) return iiwa7::to_string(r.closed_form);
  if (m.kind() == arms::Kind::kSerialDls) {
    return fmt::format("{} ({} iterations, residual {:.3g} m {:.3g} rad)", arms::to_string(r.status), r.iterations,
                       r.position_residual_m, r.orientation_residual_rad);
  }
  return fmt::format("{} ({})", arms::to_string(r.status), vlri::to_string(r.instrument));
}

}  // namespace

const char* to_string(Result r) {
  switch (r) {
    case Result::kOk: return "ok";
    case Result::kHeld: return "held";
    case Result::kTimeWentBackwards: return "time_went_backwards";
  }
  return "unknown";
}

Core::Core(const Config& config, fri::DatagramTransport& arm, can::Transport& wrist)
    : config_(config),
      mechanism_(build_mechanism(config_)),
      fri_(arm_link_config(config_, mechanism_), &arm),  // the guard on the mechanism's joints and limits
      link_(wrist, config_.wrist.link),
      home_(config_.wrist.home_enable),
      pipeline_(config_.teleop),
      compensation_([this] {
        ResponseCompensationConfig c = config_.response_compensation;  // on the daemon's cycle
        c.period_s = config_.loop.period_s;
        return c;
      }()) {
  const teleop::ConfigError e = teleop::validate(config_.teleop);
  if (e != teleop::ConfigError::kOk) {
    throw std::invalid_argument(fmt::format("teleop configuration: {}", teleop::to_string(e)));
  }
  exact::Joints home;
  home.rho_m = config_.instrument.home_rho_m;
  home.s_m = config_.wrist.thrust_m;
  home_tip_ = exact::forward_kinematics(config_.instrument.exact, home);
  wrist_sp_ = {0.0, 0.0, config_.wrist.thrust_m, 0.0};
  stats_.cycles = 0;
}

Eigen::Isometry3d Core::measured_tip(const iiwa7::Joints& q, const wrist::Task<double>& x) const {
  return mechanism_.shaft_pose(to_mechanism(mechanism_, q)) * ee_to_tip(config_.instrument.exact, x);
}

void Core::event(std::int8_t kind, std::int8_t severity, const char* source, const std::string& reason, Output& out) {
  lcmt_event e{};
  e.utime = utime(now_ns_);
  e.seq = event_seq_++;
  e.kind = kind;
  e.severity = severity;
  e.source = source;
  e.from_state = static_cast<std::int8_t>(state_);
  e.from_state_name = to_string(state_);
  e.to_state = static_cast<std::int8_t>(state_);
  e.to_state_name = to_string(state_);
  e.fault_code = static_cast<std::int32_t>(fault_);
  e.fault_bits = static_cast<std::int64_t>(fault_bits_);
  e.reason = reason;
  out.events.push_back(std::move(e));
  ++stats_.events;
}

void Core::transition(DaemonState to, const char* reason, Output& out) {
  if (to == state_) return;
  lcmt_event e{};
  e.utime = utime(now_ns_);
  e.seq = event_seq_++;
  e.kind = lcmt_event::KIND_TRANSITION;
  e.severity = (to == DaemonState::kFault || to == DaemonState::kEStop) ? lcmt_event::SEVERITY_ERROR
                                                                          : lcmt_event::SEVERITY_INFO;
  e.source = "daemon";
  e.from_state = static_cast<std::int8_t>(state_);
  e.from_state_name = to_string(state_);
  e.to_state = static_cast<std::int8_t>(to);
  e.to_state_name = to_string(to);
  e.fault_code = static_cast<std::int32_t>(fault_);
  e.fault_bits = static_cast<std::int64_t>(fault_bits_);
  e.reason = reason;
  out.events.push_back(std::move(e));
  ++stats_.events;
  const DaemonState from = state_;
  state_ = to;
  state_since_ns_ = now_ns_;
  // Entry actions.
  switch (to) {
    case DaemonState::kHoming:
      home_.start(link_, now_ns_);
      approach_active_ = false;
      approach_done_ = false;
      break;
    case DaemonState::kReady:
      if (from != DaemonState::kFollowing) pipeline_.reset();
      break;
    case DaemonState::kFault:
    case DaemonState::kDisabled:
      // A node the host no longer hears (lost heartbeats, dead transmitter) may still hear the host:
      // Disable it anyway, and stop the setpoint stream so that its watchdog disables it should the
      // Disable be lost (fault campaign: can_silent_node, can_loss_10pct).
      if (!link_.state().online || (link_.state().mode() != protocol::WristState::kDisabled &&
                                    link_.state().mode() != protocol::WristState::kFault)) {
        link_.command(protocol::Command::kDisable);
      }
      link_.stop_setpoints();
      pipeline_.reset();
      approach_active_ = false;
      break;
    case DaemonState::kEStop:
      link_.command(protocol::Command::kEStop);
      pipeline_.reset();
      approach_active_ = false;
      break;
    default:
      break;
  }
}

void Core::raise_fault(Fault f, const std::string& reason, Output& out) {
  if (state_ == DaemonState::kFault || state_ == DaemonState::kEStop) return;
  fault_ = f;
  fault_bits_ |= std::uint64_t{1} << static_cast<unsigned>(f);
  lcmt_event e{};
  e.utime = utime(now_ns_);
  e.seq = event_seq_++;
  e.kind = lcmt_event::KIND_FAULT;
  e.severity = lcmt_event::SEVERITY_ERROR;
  e.source = (f == Fault::kArmLinkLost || f == Fault::kArmSafetyStop) ? "arm"
             : (f == Fault::kWristNodeLost || f == Fault::kWristFault || f == Fault::kWristRestarted ||
                f == Fault::kHomingFailed)
                 ? "wrist"
                 : "daemon";
  e.from_state = static_cast<std::int8_t>(state_);
  e.from_state_name = to_string(state_);
  e.to_state = static_cast<std::int8_t>(DaemonState::kFault);
  e.to_state_name = to_string(DaemonState::kFault);
  e.fault_code = static_cast<std::int32_t>(f);
  e.fault_bits = static_cast<std::int64_t>(fault_bits_);
  e.reason = fmt::format("{}: {}", to_string(f), reason);
  out.events.push_back(std::move(e));
  ++stats_.events;
  transition(DaemonState::kFault, to_string(f), out);
}

void Core::handle_request(Request r, Output& out) {
  switch (r) {
    case Request::kNone:
      break;
    case Request::kEnable:
      if (state_ == DaemonState::kDisabled) transition(DaemonState::kConnecting, "enable requested", out);
      break;
    case Request::kDisable:
      if (state_ != DaemonState::kEStop && state_ != DaemonState::kFault)
        transition(DaemonState::kDisabled, "disable requested", out);
      break;
    case Request::kClearFault:
      if (state_ == DaemonState::kFault || state_ == DaemonState::kEStop) {
        const bool rest = arm_at_rest();
        if (!rest && static_cast<double>(now_ns_ - state_since_ns_) * kNsToS < config_.state_machine.clear_timeout_s) {
          event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_WARNING, "daemon",
                "clear refused: the arm is still moving", out);
          break;
        }
        fault_ = Fault::kNone;
        fault_bits_ = 0;
        event(lcmt_event::KIND_FAULT_CLEARED, lcmt_event::SEVERITY_INFO, "daemon", "faults cleared on request", out);
        transition(DaemonState::kDisabled, "fault cleared", out);
      }
      break;
    case Request::kEStop:
      if (state_ != DaemonState::kEStop) {
        transition(DaemonState::kEStop, "e-stop requested", out);
      }
      break;
  }
}

bool Core::arm_at_rest() const {
  // Measured joint speed (finite difference of monitoring messages) below 10 mrad/s on every joint.
  return qd_meas_max_rad_s_ < 0.01;
}

void Core::check_faults(Output& out) {
  // Wrist link events (from the previous cycle's link update).
  for (wrist_link::LinkEvent e; link_.poll_event(e);) {
    const bool active = state_ == DaemonState::kHoming || state_ == DaemonState::kReady ||
                        state_ == DaemonState::kFollowing;
    const std::int8_t sev = (e.kind == wrist_link::LinkEventKind::kNodeLost ||
                             e.kind == wrist_link::LinkEventKind::kFaultRaised ||
                             e.kind == wrist_link::LinkEventKind::kNodeRestarted ||
                             (e.kind == wrist_link::LinkEventKind::kParamResponse &&
                              e.param_response.status != protocol::ParamStatus::kOk))
                                ? lcmt_event::SEVERITY_WARNING
                                : lcmt_event::SEVERITY_INFO;
    event(lcmt_event::KIND_NOTICE, sev, "wrist", wrist_link::describe(e), out);
    if (!active) continue;
    switch (e.kind) {
      case wrist_link::LinkEventKind::kNodeLost:
        raise_fault(Fault::kWristNodeLost, "no heartbeat from the wrist node", out);
        break;
      case wrist_link::LinkEventKind::kNodeRestarted:
        if (state_ != DaemonState::kHoming) raise_fault(Fault::kWristRestarted, wrist_link::describe(e), out);
        break;
      case wrist_link::LinkEventKind::kFaultRaised:
        if (state_ != DaemonState::kHoming) raise_fault(Fault::kWristFault, wrist_link::describe(e), out);
        break;
      default:
        break;
    }
  }
  if ((state_ == DaemonState::kReady || state_ == DaemonState::kFollowing) && link_.state().online &&
      link_.state().mode() != protocol::WristState::kEnabled) {
    raise_fault(Fault::kWristFault,
                fmt::format("wrist node left Enabled ({})", wrist_link::to_string(link_.state().mode())), out);
  }
  // Arm link.
  const fri::EventMask ev = fri_.events();
  if (fri::has_event(ev, fri::LinkEvent::kTimeout)) {
    event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_WARNING, "arm", "FRI timeout: no monitoring message", out);
  }
  if (fri::has_event(ev, fri::LinkEvent::kCommandingStarted)) {
    event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_INFO, "arm", "FRI commanding active", out);
  }
  if (fri::has_event(ev, fri::LinkEvent::kCommandingStopped)) {
    event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_WARNING, "arm", "FRI commanding stopped", out);
  }
  // The guard's refusals are reported from actuate(): receive() clears the events answer() raised.
  const bool needs_arm = state_ == DaemonState::kHoming || state_ == DaemonState::kReady ||
                         state_ == DaemonState::kFollowing;
  if (needs_arm) {
    const auto& msg = fri_.message();
    const bool safety = msg.robot_info && msg.robot_info->safety_state &&
                        *msg.robot_info->safety_state != fri::SafetyState::kNormalOperation;
    if (safety) {
      raise_fault(Fault::kArmSafetyStop, fmt::format("safety state {}", fri::to_string(*msg.robot_info->safety_state)), out);
    } else if (fri_.timed_out()) {
      raise_fault(Fault::kArmLinkLost, "no FRI monitoring message within arm.timeout_s", out);
    } else if (!fri_.commanding()) {
      raise_fault(Fault::kArmLinkLost,
                  fmt::format("FRI session left COMMANDING_ACTIVE ({})", fri::to_string(fri_.session_state())), out);
    }
  }
}

bool Core::start_approach(Output& out) {
  exact::Solution sol;
  const exact::Result r = exact::solve(config_.instrument.exact, home_tip_, config_.wrist.thrust_m, std::nullopt,
                                       config_.instrument.solve, sol);
  if (!r.ok()) {
    raise_fault(Fault::kApproachRefused, fmt::format("instrument home: {}", exact::to_string(r.status)), out);
    return false;
  }
  // The mechanism from the measured joints (closed form: their global configuration; DLS: the
  // seed), else from its default (closed form: (+1, +1, +1); DLS: the description's home).
  arms::Request req;
  req.T_trocar_ee = exact::end_effector_pose(config_.instrument.exact, sol.q);
  req.seed = to_mechanism(mechanism_, q_meas_);
  arms::Solution arm;
  arms::Result ar = mechanism_.solve(req, arm);
  if (!ar.ok()) {
    req.seed.reset();
    ar = mechanism_.solve(req, arm);
  }
  if (!ar.ok()) {
    raise_fault(Fault::kApproachRefused, fmt::format("arm for the instrument home: {}", refusal(mechanism_, ar)), out);
    return false;
  }
  home_solution_ = sol;
  inst_cmd_ = sol.q;
  tip_target_ = home_tip_;  // reported as the commanded tip while the arm approaches it
  have_tip_target_ = true;
  approach_from_ = q_meas_;
  approach_to_ = to_fri(arm.q);
  arm_angle_cmd_ = arm.arm_angle_rad.value_or(0.0);
  double duration = 0.5;
  const double f = config_.state_machine.approach_speed_fraction;
  for (int i = 0; i < mechanism_.joint_count(); ++i) {
    // Minimum jerk: peak speed 1.875 x mean speed.
    duration = std::max(duration, 1.875 * std::abs(approach_to_[i] - approach_from_[i]) / (f * mechanism_.limits().max_speed[i]));
  }
  approach_duration_s_ = duration;
  approach_start_ns_ = now_ns_;
  approach_active_ = true;
  event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_INFO, "arm",
        fmt::format("approach to the instrument home pose: {:.2f} s, largest joint move {:.3f} rad", duration,
                    (approach_to_ - approach_from_).cwiseAbs().maxCoeff()),
        out);
  return true;
}

void Core::run_state_machine(Output& out) {
  const double in_state_s = static_cast<double>(now_ns_ - state_since_ns_) * kNsToS;
  const StateMachineConfig& sm = config_.state_machine;
  switch (state_) {
    case DaemonState::kConnecting:
      // Parameter writes only while the node is Disabled (WristLink's guard; the node refuses them
      // otherwise too): retried each cycle until then; the node's answer is logged (kParamResponse).
      if (link_.state().online && !watchdog_written_ && config_.wrist.watchdog_timeout_s > 0.0 &&
          link_.write_parameter(protocol::ParamId::kWatchdogTimeout,
                                static_cast<float>(config_.wrist.watchdog_timeout_s),
                                now_ns_) == wrist_link::ParamWriteStatus::kSent) {
        event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_INFO, "wrist",
              fmt::format("wrist WatchdogTimeout write {:.3f} s sent (wrist.watchdog_timeout_s)",
                          config_.wrist.watchdog_timeout_s),
              out);
        watchdog_written_ = true;
      }
      if (fri_.commanding() && have_q_meas_ && link_.state().online) {
        transition(DaemonState::kHoming, "arm commanding and wrist node online", out);
      } else if (in_state_s > sm.connect_timeout_s) {
        raise_fault(Fault::kConnectTimeout,
                    fmt::format("after {:.1f} s: arm {} (FRI {}), wrist node {}", sm.connect_timeout_s,
                                fri_.commanding() ? "commanding" : "not commanding",
                                fri::to_string(fri_.session_state()), link_.state().online ? "online" : "offline"),
                    out);
      }
      break;
    case DaemonState::kHoming: {
      if (!approach_active_ && !approach_done_) {
        if (!start_approach(out)) break;
      }
      home_.step(link_, now_ns_);
      if (home_.failed()) {
        raise_fault(Fault::kHomingFailed,
                    fmt::format("home-then-enable: {} (node fault {})", wrist_link::to_string(home_.error()),
                                wrist_link::to_string(home_.fault())),
                    out);
        break;
      }
      if (approach_active_) {
        const double t = static_cast<double>(now_ns_ - approach_start_ns_) * kNsToS;
        if (t >= approach_duration_s_ && (q_meas_ - approach_to_).cwiseAbs().maxCoeff() < sm.approach_tolerance_rad) {
          approach_active_ = false;
          approach_done_ = true;
          event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_INFO, "arm", "instrument at its home pose", out);
        }
      }
      if (approach_done_ && home_.done()) {
        exact_prev_ = home_solution_;
        vlri_prev_.reset();
        inst_cmd_ = home_solution_.q;
        q_cmd_ = approach_to_;
        have_q_cmd_ = true;
        wrist_sp_ = {home_solution_.q.wx_rad, home_solution_.q.wy_rad, home_solution_.q.s_m, 0.0};
        tip_target_ = home_tip_;
        have_tip_target_ = true;
        transition(DaemonState::kReady, "wrist homed and enabled, instrument at home", out);
      } else if (in_state_s > sm.homing_timeout_s) {
        raise_fault(Fault::kHomingTimeout,
                    fmt::format("after {:.1f} s: wrist procedure {}, arm approach {}", sm.homing_timeout_s,
                                wrist_link::to_string(home_.phase()), approach_done_ ? "done" : "not done"),
                    out);
      }
      break;
    }
    default:
      break;
  }
}

bool Core::control(const Input& in, Output& out) {
  const bool teleop_enabled = state_ == DaemonState::kReady || state_ == DaemonState::kFollowing;
  teleop::Input ti;
  ti.t_s = static_cast<double>(in.now_ns) * kNsToS;
  ti.enable = teleop_enabled;
  ti.master = in.master;
  if (have_q_meas_) ti.T_trocar_tool_measured = tip_meas_;
  pipeline_.update(ti, out.teleop);
  if (!teleop_enabled) return true;

  const bool follow = out.teleop.state == teleop::TeleopState::kFollowing ||
                      out.teleop.state == teleop::TeleopState::kClutched;
  if (state_ == DaemonState::kReady && follow) {
    transition(DaemonState::kFollowing, "teleop engaged", out);
  } else if (state_ == DaemonState::kFollowing && !follow) {
    transition(DaemonState::kReady,
               out.teleop.state == teleop::TeleopState::kLinkLost ? "master link lost: holding" : "teleop disengaged: holding",
               out);
  }
  if (!out.teleop.target_valid) return true;

  const Eigen::Isometry3d target = out.teleop.T_trocar_tip_target;
  const double grip = out.teleop.gripper_target_rad;
  const exact::Config& ec = config_.instrument.exact;
  exact::Joints q_inst;
  std::optional<exact::Solution> exact_sol;
  bool ok = false;
  std::string why;
  if (config_.instrument.ik == IkMode::kExact) {
    exact::Solution sol;
    const exact::Result r = exact::solve(ec, target, config_.wrist.thrust_m, exact_prev_, config_.instrument.solve, sol);
    stats_.newton_iterations += static_cast<std::uint64_t>(r.iterations);
    if (r.ok()) {
      q_inst = sol.q;
      exact_sol = sol;
      ok = true;
    } else {
      why = fmt::format("exact IK: {}", exact::to_string(r.status));
    }
  } else {
    const vlri::Config vc = exact::vlri_config(ec, config_.wrist.thrust_m);
    vlri::Joints vq;
    const vlri::Status s = vlri::inverse_kinematics(vc, target, vlri_prev_, vq);
    if (s == vlri::Status::kOk) {
      const wrist::Task<double> x = exact::task_from_vlri(ec, vq.alpha_rad, vq.beta_rad, config_.wrist.thrust_m);
      q_inst.phi_rad = vq.phi_rad;
      q_inst.psi_rad = vq.psi_rad;
      q_inst.rho_m = vq.rho_m - exact::pivot_offset_m(ec, config_.wrist.thrust_m);
      q_inst.gamma_rad = vq.gamma_rad;
      q_inst.wx_rad = x.wx_rad;
      q_inst.wy_rad = x.wy_rad;
      q_inst.s_m = x.s_m;
      vlri_prev_ = vq;
      ok = true;
    } else {
      why = fmt::format("VLRI IK: {}", vlri::to_string(s));
    }
  }
  arms::Solution arm;
  if (ok) {
    // The driving mechanism, warm-started from (and continuous with) the last joint targets.
    arms::Request req;
    req.T_trocar_ee = exact::end_effector_pose(ec, q_inst);
    if (have_q_cmd_) {
      req.previous = to_mechanism(mechanism_, q_cmd_);
    } else if (have_q_meas_ && mechanism_.kind() != arms::Kind::kIiwa7ClosedForm) {
      req.seed = to_mechanism(mechanism_, q_meas_);
    }
    const arms::Result ar = mechanism_.solve(req, arm);
    stats_.mechanism_iterations += static_cast<std::uint64_t>(ar.iterations);
    if (!ar.ok()) {
      ok = false;
      why = fmt::format("arm IK: {}", refusal(mechanism_, ar));
    }
  }
  if (!ok) {
    ++stats_.ik_refused;
    ++ik_failures_in_row_;
    if (!ik_refusal_reported_) {
      event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_WARNING, "daemon", why + " (holding)", out);
      ik_refusal_reported_ = true;
    }
    if (state_ == DaemonState::kFollowing && ik_failures_in_row_ > config_.state_machine.max_ik_failures) {
      raise_fault(Fault::kIkFailures, why, out);
    }
    return false;
  }
  ik_failures_in_row_ = 0;
  ik_refusal_reported_ = false;
  const protocol::Setpoint<double> sp{q_inst.wx_rad, q_inst.wy_rad, q_inst.s_m, grip};
  const wrist_link::SetpointCheck check = wrist_link::check_setpoint(sp, config_.wrist.link.limits);
  if (check != wrist_link::SetpointCheck::kOk) {
    ++stats_.wrist_refused;
    ++stats_.ik_refused;
    if (!ik_refusal_reported_) {
      event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_WARNING, "wrist",
            fmt::format("wrist setpoint refused: {} (holding)", wrist_link::to_string(check)), out);
      ik_refusal_reported_ = true;
    }
    return false;
  }
  if (exact_sol) exact_prev_ = exact_sol;
  inst_cmd_ = q_inst;
  q_cmd_ = to_fri(arm.q);
  arm_angle_cmd_ = arm.arm_angle_rad.value_or(0.0);
  have_q_cmd_ = true;
  wrist_sp_ = sp;
  tip_target_ = target;
  have_tip_target_ = true;
  return true;
}

void Core::actuate(Output& out) {
  fri::Command cmd;
  out.arm_commanded = false;
  // response_compensation (issue 7): while the tool follows (or holds), the arm's joint targets and
  // the wrist's setpoint pass through each other's response model (bumpless start on entry).
  CompensationSignals sent{q_cmd_, wrist_sp_};
  if ((state_ == DaemonState::kReady || state_ == DaemonState::kFollowing) && have_q_cmd_) {
    if (!compensation_active_) compensation_.reset(sent);
    compensation_active_ = true;
    CompensationSignals filtered;
    compensation_.update(sent, filtered);  // kNonFinite repeats the last output
    sent = filtered;
  } else {
    compensation_active_ = false;
  }
  // end response_compensation
  switch (state_) {
    case DaemonState::kHoming:
      if (approach_active_ || approach_done_) {
        const double t = static_cast<double>(now_ns_ - approach_start_ns_) * kNsToS;
        const double s = approach_done_ ? 1.0 : min_jerk(t / approach_duration_s_);
        cmd.joint_position_rad = approach_from_ + s * (approach_to_ - approach_from_);
        out.arm_commanded = true;
      }
      break;
    case DaemonState::kReady:
    case DaemonState::kFollowing:
      if (have_q_cmd_) {
        cmd.joint_position_rad = sent.arm_q_rad;  // = q_cmd_ unless response_compensation is on
        out.arm_commanded = true;
      }
      break;
    default:
      break;  // hold: the guard brakes to rest within its limits
  }
  if (cmd.joint_position_rad) out.arm_q_cmd_rad = *cmd.joint_position_rad;
  const fri::TxResult tx = fri_.answer(cmd, now_ns_);
  // The command guard's verdict on this target: a refusal is reported when it starts, a persistent
  // one (arm.max_guard_refusals in a row: the arm holds while the operator's target is elsewhere)
  // is a fault, never a silent freeze while "following".
  if (cmd.joint_position_rad && tx != fri::TxResult::kNotDue && tx != fri::TxResult::kIdle &&
      fri_.guard_report().refused()) {
    const fri::GuardReport& g = fri_.guard_report();
    const std::string why =
        g.refused_distance
            ? fmt::format("target jumped {:.3f} rad (A{}) from both the last command and the last accepted target "
                          "(arm.refuse_distance_rad {:.3f})",
                          g.jump_rad, g.jump_joint + 1, config_.arm.client.guard.refuse_distance_rad)
        : g.refused_non_finite ? std::string("non-finite target")
        : g.invalid_period     ? std::string("invalid command period")
                               : std::string("no target");
    if (g.refused_in_row == 1) {
      event(lcmt_event::KIND_NOTICE, lcmt_event::SEVERITY_WARNING, "arm",
            fmt::format("FRI command guard refused a target (holding): {}", why), out);
    }
    if (g.persistent) {
      raise_fault(Fault::kArmCommandRefused,
                  fmt::format("FRI command guard refused {} targets in a row (arm held): {}", g.refused_in_row, why),
                  out);
    }
  }

  if (state_ == DaemonState::kReady || state_ == DaemonState::kFollowing) {
    link_.set_setpoint(have_q_cmd_ ? sent.wrist : wrist_sp_);  // = wrist_sp_ unless response_compensation is on
  }
  link_.update(now_ns_);
  out.wrist_cmd = link_.setpoint();
}

void Core::report(const Input& in, Output& out) {
  const exact::Config& ec = config_.instrument.exact;
  lcmt_robot_state& rs = out.robot_state;
  rs.utime = utime(now_ns_);
  rs.cycle = static_cast<std::int64_t>(stats_.cycles);
  rs.state = static_cast<std::int8_t>(state_);
  rs.state_name = to_string(state_);
  rs.fault_code = static_cast<std::int32_t>(fault_);
  rs.fault_bits = static_cast<std::int64_t>(fault_bits_);

  // Commanded instrument joints (phi, psi, rho, gamma, alpha, beta).
  double alpha = 0.0, beta = 0.0;
  exact::vlri_from_task(ec, exact::task(inst_cmd_), alpha, beta);
  const double vi_cmd[6] = {inst_cmd_.phi_rad, inst_cmd_.psi_rad, inst_cmd_.rho_m, inst_cmd_.gamma_rad, alpha, beta};
  std::copy(vi_cmd, vi_cmd + 6, rs.vi_q_cmd);
  put_vec(tip_target_.translation(), rs.tip_pos_cmd_m);
  put_quat(tip_target_.linear(), rs.tip_quat_cmd);
  rs.arm_joint_count = static_cast<std::int8_t>(mechanism_.joint_count());  // slots beyond it: 0
  for (int i = 0; i < 7; ++i) {
    rs.arm_q_cmd_rad[i] = q_cmd_[i];
    rs.arm_q_meas_rad[i] = q_meas_[i];
  }
  rs.arm_angle_cmd_rad = arm_angle_cmd_;
  // The arm angle is the closed form's parametrisation; other mechanisms report 0.
  const auto* closed_form = std::get_if<arms::Iiwa7ClosedForm>(&mechanism_.implementation());
  rs.arm_angle_meas_rad = closed_form ? iiwa7::arm_angle(closed_form->config(), q_meas_).psi_rad : 0.0;
  rs.wrist_bend_cmd_rad[0] = out.wrist_cmd.pitch_rad;
  rs.wrist_bend_cmd_rad[1] = out.wrist_cmd.yaw_rad;
  rs.wrist_thrust_cmd_m = out.wrist_cmd.thrust_m;
  rs.wrist_grip_cmd_rad = out.wrist_cmd.grip_rad;
  rs.wrist_bend_meas_rad[0] = x_meas_.wx_rad;
  rs.wrist_bend_meas_rad[1] = x_meas_.wy_rad;
  rs.wrist_thrust_meas_m = x_meas_.s_m;
  rs.wrist_grip_meas_rad = grip_meas_;
  const auto& ns = link_.state();
  for (int i = 0; i < 4; ++i) {
    rs.wrist_motor_pos_m[i] = ns.motor_position.valid ? ns.motor_position.value.q_m[static_cast<std::size_t>(i)] : 0.0;
    rs.wrist_motor_current_A[i] = ns.motor_current.valid ? ns.motor_current.value.i_A[static_cast<std::size_t>(i)] : 0.0;
  }
  out.measured_valid = have_q_meas_;
  // The shaft pose of the measured joints, once: for the telemetry and the wrench below.
  const Eigen::Isometry3d T_ee =
      have_q_meas_ ? mechanism_.shaft_pose(to_mechanism(mechanism_, q_meas_)) : Eigen::Isometry3d::Identity();
  if (have_q_meas_) {
    const vlri::Joints vm = shaft_from_ee(T_ee, ec.shaft_length_m);
    double am_alpha = 0.0, am_beta = 0.0;
    exact::vlri_from_task(ec, x_meas_, am_alpha, am_beta);
    const double vi_meas[6] = {vm.phi_rad, vm.psi_rad, vm.rho_m, vm.gamma_rad, am_alpha, am_beta};
    std::copy(vi_meas, vi_meas + 6, rs.vi_q_meas);
    put_vec(tip_meas_.translation(), rs.tip_pos_meas_m);
    put_quat(tip_meas_.linear(), rs.tip_quat_meas);
    const exact::TipError te = exact::tip_error(tip_target_, tip_meas_);
    rs.tip_pos_error_m = te.position_m;
    rs.tip_rot_error_rad = te.orientation_rad;
    rs.rcm_error_m = arms::rcm_error_m(T_ee);  // trocar point to the shaft line, FK of the measured joints
    out.tip_error_m = te.position_m;
    out.rcm_error_m = rs.rcm_error_m;
  }
  // The IK's own error: the target vs the exact FK of what was commanded.
  out.tip_model_error_m = (exact::forward_kinematics(ec, inst_cmd_).translation() - tip_target_.translation()).norm();

  // Wrench.
  lcmt_wrench_estimate& w = out.wrench;
  w.utime = utime(now_ns_);
  const bool tf_fresh = ns.tip_force.valid &&
                        static_cast<double>(now_ns_ - ns.tip_force.host_ns) * kNsToS < config_.force.wrist_force_max_age_s;
  w.wrist_force_status = static_cast<std::int8_t>(ns.tip_force.value.status);
  w.wrist_force_valid = tf_fresh && ns.tip_force.value.status == protocol::ForceStatus::kValid;
  w.wrist_tip_force_N[0] = ns.tip_force.value.fx_N;
  w.wrist_tip_force_N[1] = ns.tip_force.value.fy_N;
  w.wrist_tip_force_N[2] = ns.tip_force.value.fz_N;
  w.arm_torque_valid = have_tau_ext_;
  for (int i = 0; i < 7; ++i) w.arm_ext_torque_Nm[i] = tau_ext_[i];
  w.tip_wrench_valid = false;
  if (have_q_meas_ && (have_tau_ext_ || w.wrist_force_valid)) {
    Eigen::Matrix<double, 6, 1> wrench = Eigen::Matrix<double, 6, 1>::Zero();
    if (have_tau_ext_) {
      wrench = tip_wrench_from_joint_torques(mechanism_, ee_to_tip(ec, x_meas_), q_meas_, tau_ext_,
                                             config_.force.damping);
    }
    if (w.wrist_force_valid) {
      // The wrist's estimate is local to the tip (no trocar friction, no arm model error): it
      // replaces the arm's force; the torque stays the arm's.
      const Eigen::Vector3d f_b(ns.tip_force.value.fx_N, ns.tip_force.value.fy_N, ns.tip_force.value.fz_N);
      const Eigen::Matrix3d R_trocar_b = T_ee.linear() * exact::base_in_frame4(ec).linear();
      wrench.head<3>() = R_trocar_b * f_b;
    }
    for (int i = 0; i < 6; ++i) w.tip_wrench_N_Nm[i] = wrench[i];
    w.tip_wrench_valid = true;
  }

  // Master.
  lcmt_master_state& m = out.master;
  if (in.master) {
    const teleop::MasterSample& s = *in.master;
    m.utime = static_cast<std::int64_t>(s.rx_time_s * 1e6);
    m.master_utime = static_cast<std::int64_t>(s.sender_time_ns / 1000);
    m.seq = s.sequence;
    m.fresh = in.master_fresh;
    put_vec(s.reading.p_master_handle_m, m.position_m);
    m.quat[0] = s.reading.q_master_handle.w();
    m.quat[1] = s.reading.q_master_handle.x();
    m.quat[2] = s.reading.q_master_handle.y();
    m.quat[3] = s.reading.q_master_handle.z();
    m.gripper_rad = s.reading.gripper_rad;
    m.buttons = static_cast<std::int32_t>(s.reading.buttons);
    m.clutch = s.reading.pressed(teleop::buttons::kClutch);
  } else {
    m = lcmt_master_state{};
    m.utime = utime(now_ns_);
  }

  // Link statistics (the master's counters are the shell's: it owns the receiver).
  lcmt_link_stats& l = out.link_stats;
  l.utime = utime(now_ns_);
  l.fri_session_state = static_cast<std::int8_t>(fri_.session_state());
  l.fri_session_state_name = fri::to_string(fri_.session_state());
  l.fri_quality = static_cast<std::int8_t>(fri_.quality());
  const fri::LinkStatistics& fs = fri_.statistics();
  l.fri_rx = static_cast<std::int64_t>(fs.accepted);
  l.fri_tx = static_cast<std::int64_t>(fs.answers);
  l.fri_rejects = static_cast<std::int64_t>(fs.datagrams - fs.accepted);
  l.fri_lost = static_cast<std::int64_t>(fs.lost);
  l.fri_latency_mean_s = fs.answer_latency.mean_ns() * 1e-9;
  l.fri_latency_p99_s = static_cast<double>(fs.answer_latency.quantile_ns(0.99)) * 1e-9;
  const wrist_link::LinkStats& ws = link_.stats();
  const protocol::RxCounters& rc = link_.rx_counters();
  l.can_tx = static_cast<std::int64_t>(ws.setpoints_sent + ws.mode_commands_sent);
  l.can_tx_failures = static_cast<std::int64_t>(ws.send_failures);
  l.can_rx = static_cast<std::int64_t>(ws.frames_received);
  l.can_rx_accepted = static_cast<std::int64_t>(ws.frames_accepted);
  l.can_reject_unknown_id = rc.unknown_id;
  l.can_reject_wrong_direction = rc.wrong_direction;
  l.can_reject_wrong_dlc = rc.wrong_dlc;
  l.can_reject_bad_crc = rc.bad_crc;
  l.can_reject_out_of_range = rc.out_of_range;
  l.can_reject_repeated = rc.repeated;
  l.can_reject_wrong_sequence = rc.wrong_sequence;
  l.can_lost_frames = rc.lost_frames;
  l.can_node_rejects = ns.heartbeat.valid ? static_cast<std::int64_t>(ns.heartbeat.value.rx_reject_count) : 0;
  l.can_bus_errors = static_cast<std::int64_t>(ws.bus_events);
  l.can_tec = ns.heartbeat.value.can_tec;
  l.can_rec = ns.heartbeat.value.can_rec;

  // Status for the console: the tool as measured.
  teleop::wire::StatusPacket& st = out.status;
  st.state = static_cast<std::uint8_t>(out.teleop.state);
  st.following = out.teleop.following;
  st.reasons = out.teleop.reasons.bits;
  st.echo_sequence = in.master ? in.master->sequence : 0;
  st.misalignment_rad = out.teleop.misalignment_rad;
  st.misalignment_rotvec_master_rad = out.teleop.misalignment_rotvec_master_rad;
  st.p_trocar_tool_m = tip_meas_.translation();
  st.q_trocar_tool = Eigen::Quaterniond(tip_meas_.linear()).normalized();
}

Result Core::update(const Input& in, Output& out) {
  out.events.clear();
  if (have_time_ && in.now_ns < now_ns_) return Result::kTimeWentBackwards;
  if (!have_time_) state_since_ns_ = in.now_ns;
  have_time_ = true;
  now_ns_ = in.now_ns;
  ++stats_.cycles;

  // Sense.
  const fri::RxResult rx = fri_.receive(now_ns_);
  if (rx == fri::RxResult::kNewMessage && fri_.message().monitor_data) {
    const auto& md = *fri_.message().monitor_data;
    if (auto q = fri::to_joints(md.measured_joint_position, fri_.joint_count())) {
      if (have_q_meas_ && now_ns_ > q_meas_ns_) {
        qd_meas_max_rad_s_ = (*q - q_meas_).cwiseAbs().maxCoeff() / (static_cast<double>(now_ns_ - q_meas_ns_) * kNsToS);
      }
      q_meas_ns_ = now_ns_;
      q_meas_ = *q;
      have_q_meas_ = true;
    }
    if (auto t = fri::to_joints(md.external_torque, fri_.joint_count())) {
      tau_ext_ = *t;
      have_tau_ext_ = true;
    }
  }
  const auto& ns = link_.state();
  if (ns.joint.valid) {
    x_meas_ = {ns.joint.value.pitch_rad, ns.joint.value.yaw_rad, ns.joint.value.thrust_m};
    grip_meas_ = ns.joint.value.grip_rad;
  } else {
    x_meas_ = {wrist_sp_.pitch_rad, wrist_sp_.yaw_rad, wrist_sp_.thrust_m};
  }
  if (x_meas_.s_m <= 0.0) x_meas_.s_m = config_.wrist.thrust_m;  // before homing: no pose yet
  if (have_q_meas_) tip_meas_ = measured_tip(q_meas_, x_meas_);

  // Check, mode.
  handle_request(in.request, out);
  check_faults(out);
  run_state_machine(out);

  // Control, actuate.
  const bool controlled = control(in, out);
  actuate(out);
  if (state_ == DaemonState::kFollowing) ++stats_.following_cycles;

  // Report.
  report(in, out);
  out.state = state_;
  out.fault = fault_;
  const bool arm_moving = state_ == DaemonState::kHoming || state_ == DaemonState::kReady ||
                          state_ == DaemonState::kFollowing;
  out.safe = !arm_moving && link_.state().mode() != protocol::WristState::kEnabled &&
             link_.state().mode() != protocol::WristState::kHoming;
  return controlled ? Result::kOk : Result::kHeld;
}

}  // namespace laprob::daemon
