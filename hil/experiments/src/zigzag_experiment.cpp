#include "laprob/experiments/zigzag_experiment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "laprob/common/exact_instrument.hpp"

namespace laprob::experiments {

std::vector<Pin> phantom_pins(const ZigzagConfig& c) {
  std::vector<Pin> pins;
  const double mid = 0.5 * (c.pins_per_row - 1);
  for (int i = 0; i < c.pins_per_row; ++i) {
    pins.push_back({Eigen::Vector3d((i - mid) * c.pitch_m, -0.5 * c.row_gap_m, c.depth_m), c.pin_radius_m,
                    fmt::format("A{}", i)});
  }
  for (int i = 0; i + 1 < c.pins_per_row; ++i) {
    pins.push_back({Eigen::Vector3d((i + 0.5 - mid) * c.pitch_m, 0.5 * c.row_gap_m, c.depth_m), c.pin_radius_m,
                    fmt::format("B{}", i)});
  }
  return pins;
}

ZigzagTrajectory::ZigzagTrajectory(const Eigen::Matrix3d& R_tool, const ZigzagConfig& config,
                                   const std::vector<Pin>& pins, std::uint64_t seed)
    : R_tool_(R_tool), lift_m_(config.lift_m) {
  // The zigzag A0 B0 A1 B1 ... A(n-1); every other pass backwards.
  const std::size_t n = static_cast<std::size_t>(config.pins_per_row);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < n; ++i) {
    order.push_back(i);
    if (i + 1 < n) order.push_back(n + i);
  }
  std::vector<std::size_t> path;
  for (int p = 0; p < config.passes; ++p) {
    if (p % 2 == 0) {
      path.insert(path.end(), order.begin(), order.end());
    } else {
      path.insert(path.end(), order.rbegin() + 1, order.rend());  // the turning pin is not touched twice
    }
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> aim(0.0, config.aim_sigma_m);
  std::uniform_real_distribution<double> stretch(0.8, 1.2);
  // Start hovering above the first pin; each stroke ends on the next aim point, then a dwell.
  Eigen::Vector3d from = pins[path.front()].center_m - Eigen::Vector3d(0.0, 0.0, config.lift_m);
  double t = 0.0;
  for (std::size_t idx : path) {
    const Eigen::Vector3d to = pins[idx].center_m + Eigen::Vector3d(aim(rng), aim(rng), 0.0);
    const double d = config.move_s * stretch(rng);
    strokes_.push_back({t, d, from, to});
    visits_.push_back({idx, t + d, t + d + config.dwell_s, to});
    t += d + config.dwell_s;
    from = to;
  }
  duration_s_ = t;
}

Eigen::Isometry3d ZigzagTrajectory::at(double t_s) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_tool_;
  T.translation() = strokes_.front().from_m;
  for (const Stroke& s : strokes_) {
    if (t_s < s.start_s) break;
    const double tau = std::clamp((t_s - s.start_s) / s.duration_s, 0.0, 1.0);
    const double m = min_jerk(tau);
    Eigen::Vector3d p = s.from_m + m * (s.to_m - s.from_m);
    // The arc between pins: up (towards the trocar, -z) and back down within the stroke. The first
    // stroke only descends from hovering above the first pin.
    if (&s != &strokes_.front()) p.z() -= lift_m_ * std::sin(M_PI * m);
    T.translation() = p;
  }
  return T;
}

ZigzagResult run_zigzag(const ExperimentSetup& setup, const Variant& variant, bool keep_samples) {
  ZigzagResult r;
  r.variant = variant;
  r.pins = phantom_pins(setup.zigzag);
  const daemon::Config cfg = daemon_config(setup, variant);
  LockstepRig rig(cfg, arm_sim_config(setup), wrist_node_options(setup));
  if (!rig.bring_up(60000)) {
    r.error = fmt::format("bring-up: state {}, fault {}", daemon::to_string(rig.core().state()),
                          daemon::to_string(rig.core().fault()));
    return r;
  }
  exact::Joints home;
  home.rho_m = 0.1;
  home.s_m = cfg.wrist.thrust_m;
  const Eigen::Matrix3d R_tool = exact::forward_kinematics(cfg.instrument.exact, home).linear();
  const ZigzagTrajectory trajectory(R_tool, setup.zigzag, r.pins, setup.seed + 1000);
  HandConfig hc = setup.hand;
  hc.seed = setup.seed + 1000;
  hc.tremor_position_rms_m = setup.zigzag.tremor_position_rms_m;
  hc.tremor_orientation_rms_rad = setup.zigzag.tremor_orientation_rms_rad;
  TeleopHand hand(cfg.teleop, trajectory, hc);
  rig.set_master_source(&hand);
  const double total_s = 10.0 + hc.approach_s + hc.settle_s + trajectory.duration_s() + hc.rest_s;
  const int max_cycles = static_cast<int>(total_s * 1000.0);
  std::vector<Sample> samples;
  LimitCounter limits;
  for (int k = 0; k < max_cycles && !hand.finished(); ++k) {
    const daemon::Output& o = rig.cycle();
    if (o.state == daemon::DaemonState::kFault || o.state == daemon::DaemonState::kEStop) {
      r.error = fmt::format("fault {} at trajectory time {:.3f} s", daemon::to_string(o.fault), hand.trajectory_time_s());
      return r;
    }
    if (hand.phase() != HandPhase::kTrajectory) continue;
    if (o.state != daemon::DaemonState::kFollowing) {
      r.error = fmt::format("not following ({}) at {:.3f} s", daemon::to_string(o.state), hand.trajectory_time_s());
      return r;
    }
    if (samples.empty()) limits.start(rig);
    limits.add(rig);
    samples.push_back(sample_of(rig, hand.trajectory_time_s()));
  }
  if (!hand.finished() || samples.size() < 10) {
    r.error = fmt::format("the hand did not finish (phase {})", to_string(hand.phase()));
    return r;
  }
  r.teleop_limited = limits.teleop_limited();
  r.teleop_limited_by = limits.teleop_limited_by();
  r.arm_guard_limited = limits.arm_limited(rig);
  r.arm_guard_refused = limits.arm_refused(rig);
  if (r.arm_guard_refused > 0) {
    r.error = fmt::format("the arm's command guard refused {} targets (the arm held)", r.arm_guard_refused);
    return r;
  }
  const double period = cfg.loop.period_s;
  const std::size_t n = samples.size();
  std::vector<Eigen::Vector3d> commanded(n);
  for (std::size_t k = 0; k < n; ++k) commanded[k] = samples[k].tip_cmd_m;
  const std::size_t window = static_cast<std::size_t>(std::lround(1.0 / period));
  for (std::size_t k = 0; k < n; ++k) {
    const Sample& s = samples[k];
    const Eigen::Vector3d e = s.tip_exec_m - s.tip_cmd_m;
    r.error_m.add(e);
    r.error_norm_m.add(e.norm());
    const std::size_t a = k > window ? k - window : 0;
    const std::size_t b = std::min(n, k + window + 1);
    const std::vector<Eigen::Vector3d> near(commanded.begin() + static_cast<std::ptrdiff_t>(a),
                                            commanded.begin() + static_cast<std::ptrdiff_t>(b));
    r.path_deviation_m.add(*distance_to_path(s.tip_exec_m, near));
    if (k > 0) r.path_length_m += (commanded[k] - commanded[k - 1]).norm();
  }
  Eigen::MatrixXd c(static_cast<Eigen::Index>(n), 3), x(static_cast<Eigen::Index>(n), 3);
  for (std::size_t k = 0; k < n; ++k) {
    c.row(static_cast<Eigen::Index>(k)) = samples[k].tip_cmd_m.transpose();
    x.row(static_cast<Eigen::Index>(k)) = samples[k].tip_exec_m.transpose();
  }
  r.tip_lag = estimate_lag(c, x, period, 300);
  r.lags = identify_lags(samples, period, 300);
  for (const Visit& v : trajectory.visits()) {
    VisitResult vr;
    vr.pin = v.pin;
    vr.commanded_m = vr.executed_m = 1e9;
    const Eigen::Vector3d& centre = r.pins[v.pin].center_m;
    for (const Sample& s : samples) {
      if (s.t_s < v.arrive_s - 0.25 || s.t_s > v.leave_s + 0.25) continue;
      vr.commanded_m = std::min(vr.commanded_m, (s.tip_cmd_m - centre).norm());
      vr.executed_m = std::min(vr.executed_m, (s.tip_exec_m - centre).norm());
    }
    vr.hit = vr.executed_m <= r.pins[v.pin].radius_m;
    r.visits.push_back(vr);
  }
  r.ik_refused = rig.core().stats().ik_refused;
  if (keep_samples) r.samples = std::move(samples);
  r.ok = true;
  return r;
}

}  // namespace laprob::experiments
