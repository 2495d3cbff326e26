#include "laprob/experiments/rotation_experiment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace laprob::experiments {

RotationTrajectory::RotationTrajectory(const exact::Config& instrument, double thrust_m, const RotationConfig& config,
                                       std::uint64_t seed)
    : instrument_(instrument), thrust_m_(thrust_m), config_(config), motion_(Eigen::Vector3d::Zero()) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double two_pi = 2.0 * M_PI;
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  double start = 0.0;
  double prev_start = 0.0, prev_end = 0.0;
  // Enough submovements to fill the duration (each ends before the duration's end or at it).
  while (start < config_.duration_s) {
    const double bend = config_.max_bend_rad * (config_.min_bend_fraction + (1.0 - config_.min_bend_fraction) * u01(rng));
    const double azimuth = two_pi * u01(rng);
    const double roll = config_.min_roll_rad + (config_.max_roll_rad - config_.min_roll_rad) * u01(rng);
    const Eigen::Vector3d target(bend * std::cos(azimuth), bend * std::sin(azimuth), roll);
    const double bend_distance = (target - last).head<2>().norm();
    const double roll_distance = std::abs(target[2] - last[2]);
    // The slowest of: peak speed and peak acceleration of bend and roll (a minimum-jerk move of D
    // over T peaks at 1.875 D / T in speed and 5.77 D / T^2 in acceleration).
    double duration = std::max({kMinJerkPeakRate * bend_distance / config_.peak_bend_rate_rad_s,
                                kMinJerkPeakRate * roll_distance / config_.peak_roll_rate_rad_s,
                                std::sqrt(kMinJerkPeakAccel * bend_distance / config_.peak_bend_accel_rad_s2),
                                std::sqrt(kMinJerkPeakAccel * roll_distance / config_.peak_roll_accel_rad_s2)}) *
                      (1.0 + 0.3 * u01(rng));
    duration = std::clamp(duration, config_.min_move_s, config_.max_move_s);
    if (motion_.size() > 0) {
      if (u01(rng) < config_.pause_probability) {
        start = prev_end + 0.1 + 0.5 * u01(rng);
      } else {
        const double f = config_.overlap_min + (config_.overlap_max - config_.overlap_min) * u01(rng);
        start = prev_start + f * (prev_end - prev_start);
      }
      duration = std::max(duration, prev_end - start + 0.05);  // ends after the last one (convexity)
    }
    if (start >= config_.duration_s) break;
    motion_.add(start, duration, target);
    prev_start = start;
    prev_end = start + duration;
    last = target;
  }
}

Eigen::Vector3d RotationTrajectory::angles_at(double t_s) const { return motion_.at(t_s); }

Eigen::Isometry3d RotationTrajectory::at(double t_s) const {
  const Eigen::Vector3d a = angles_at(t_s);
  exact::Joints q;
  q.rho_m = 0.1;  // the orientation does not depend on the shaft's insertion
  q.gamma_rad = a[2];
  q.wx_rad = a[0];
  q.wy_rad = a[1];
  q.s_m = thrust_m_;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = exact::forward_kinematics(instrument_, q).linear();
  T.translation() = config_.tip_m;
  return T;
}

Coverage coverage_of(const RotationTrajectory& t, double period_s) {
  Coverage c;
  c.submovements = t.submovements();
  RunningStats rate;
  Eigen::Quaterniond prev(t.at(0.0).linear());
  c.min_roll_rad = c.max_roll_rad = t.angles_at(0.0)[2];
  const int n = static_cast<int>(std::floor(t.duration_s() / period_s));
  for (int k = 1; k <= n; ++k) {
    const double ts = k * period_s;
    const Eigen::Vector3d a = t.angles_at(ts);
    c.max_bend_rad = std::max(c.max_bend_rad, std::hypot(a[0], a[1]));
    c.min_roll_rad = std::min(c.min_roll_rad, a[2]);
    c.max_roll_rad = std::max(c.max_roll_rad, a[2]);
    const Eigen::Quaterniond q(t.at(ts).linear());
    rate.add(q.angularDistance(prev) / period_s);
    prev = q;
  }
  c.mean_rate_rad_s = rate.mean();
  c.peak_rate_rad_s = rate.max();
  return c;
}

RotationResult run_rotation(const ExperimentSetup& setup, const Variant& variant, bool keep_samples) {
  RotationResult r;
  r.variant = variant;
  const daemon::Config cfg = daemon_config(setup, variant);
  LockstepRig rig(cfg, arm_sim_config(setup), wrist_node_options(setup));
  const std::int64_t t_enable = rig.now();
  if (!rig.bring_up(60000)) {
    r.error = fmt::format("bring-up: state {}, fault {}", daemon::to_string(rig.core().state()),
                          daemon::to_string(rig.core().fault()));
    return r;
  }
  const RotationTrajectory trajectory(cfg.instrument.exact, cfg.wrist.thrust_m, setup.rotation, setup.seed);
  r.coverage = coverage_of(trajectory, cfg.loop.period_s);
  HandConfig hc = setup.hand;
  hc.seed = setup.seed;
  hc.tremor_position_rms_m = 0.0;  // the translation is fixed
  hc.tremor_orientation_rms_rad = setup.rotation.tremor_orientation_rms_rad;
  TeleopHand hand(cfg.teleop, trajectory, hc);
  rig.set_master_source(&hand);
  const double total_s = 10.0 + hc.approach_s + hc.settle_s + trajectory.duration_s() + hc.rest_s;
  const int max_cycles = static_cast<int>(total_s / (static_cast<double>(LockstepRig::kCycleNs) * 1e-9));
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(trajectory.duration_s() / cfg.loop.period_s) + 2);
  bool started = false;
  LimitCounter limits;
  for (int k = 0; k < max_cycles && !hand.finished(); ++k) {
    const daemon::Output& o = rig.cycle();
    if (o.state == daemon::DaemonState::kFault || o.state == daemon::DaemonState::kEStop) {
      r.error = fmt::format("fault {} at trajectory time {:.3f} s", daemon::to_string(o.fault), hand.trajectory_time_s());
      return r;
    }
    if (hand.phase() != HandPhase::kTrajectory) continue;
    if (!started) {
      started = true;
      r.setup_s = static_cast<double>(rig.now() - t_enable) * 1e-9;
      limits.start(rig);
    }
    limits.add(rig);
    if (o.state != daemon::DaemonState::kFollowing) {
      r.error = fmt::format("not following ({}) at trajectory time {:.3f} s", daemon::to_string(o.state),
                            hand.trajectory_time_s());
      return r;
    }
    const Sample s = sample_of(rig, hand.trajectory_time_s());
    if (!rig.truth().wrist_valid) {
      r.error = "the wrist's measured pose is not valid";
      return r;
    }
    r.exec_m.add(s.tip_exec_m);
    r.cmd_m.add(s.tip_cmd_m);
    r.daemon_m.add(s.tip_daemon_m);
    r.error_m.add((s.tip_exec_m - s.tip_cmd_m).norm());
    r.orientation_error_rad.add(s.orientation_error_rad);
    samples.push_back(s);
  }
  if (!hand.finished()) {
    r.error = fmt::format("the hand did not finish (phase {})", to_string(hand.phase()));
    return r;
  }
  r.ik_refused = rig.core().stats().ik_refused;
  r.teleop_limited = limits.teleop_limited();
  r.teleop_limited_by = limits.teleop_limited_by();
  r.arm_guard_limited = limits.arm_limited(rig);
  r.arm_guard_refused = limits.arm_refused(rig);
  if (r.arm_guard_refused > 0) {
    r.error = fmt::format("the arm's command guard refused {} targets (the arm held): the motion asks more than "
                          "arm.max_acceleration_rad_s2 / refuse_distance_rad allow",
                          r.arm_guard_refused);
    return r;
  }
  r.lags = identify_lags(samples, cfg.loop.period_s, 300);
  if (keep_samples) r.samples = std::move(samples);
  r.ok = true;
  return r;
}

}  // namespace laprob::experiments
