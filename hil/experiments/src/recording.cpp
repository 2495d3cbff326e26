#include "laprob/experiments/recording.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "laprob/common/exact_instrument.hpp"

namespace laprob::experiments {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

Eigen::Vector3d vec(const double v[3]) { return {v[0], v[1], v[2]}; }

Eigen::Quaterniond quat(const double q[4]) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized(); }

}  // namespace

Sample sample_of(const LockstepRig& rig, double t_s) {
  const daemon::Output& o = rig.out();
  const lcmt_robot_state& rs = o.robot_state;
  const daemon::Config& cfg = rig.core().config();
  const Truth& tr = rig.truth();
  Sample s;
  s.t_s = t_s;
  s.tip_cmd_m = vec(rs.tip_pos_cmd_m);
  const Eigen::Isometry3d exec = rig.core().measured_tip(tr.arm_q_rad, tr.wrist);
  s.tip_exec_m = exec.translation();
  s.tip_daemon_m = vec(rs.tip_pos_meas_m);
  s.orientation_error_rad = quat(rs.tip_quat_cmd).angularDistance(Eigen::Quaterniond(exec.linear()));
  for (int i = 0; i < 7; ++i) {
    s.arm_ik_rad[i] = rs.arm_q_cmd_rad[i];
    s.arm_sent_rad[i] = o.arm_q_cmd_rad[i];
  }
  s.arm_meas_rad = tr.arm_q_rad;
  const wrist::Task<double> ik =
      exact::task_from_vlri(cfg.instrument.exact, rs.vi_q_cmd[4], rs.vi_q_cmd[5], o.wrist_cmd.thrust_m);
  s.wrist_ik = {ik.wx_rad, ik.wy_rad, ik.s_m};
  s.wrist_sent = {o.wrist_cmd.pitch_rad, o.wrist_cmd.yaw_rad, o.wrist_cmd.thrust_m};
  s.wrist_meas = {tr.wrist.wx_rad, tr.wrist.wy_rad, tr.wrist.s_m};
  s.gamma_cmd_rad = rs.vi_q_cmd[3];
  return s;
}

LagReport identify_lags(const std::vector<Sample>& samples, double period_s, int max_lag_samples) {
  const Eigen::Index n = static_cast<Eigen::Index>(samples.size());
  Eigen::MatrixXd a_ik(n, 7), a_sent(n, 7), a_meas(n, 7), w_ik(n, 2), w_sent(n, 2), w_meas(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Sample& s = samples[static_cast<std::size_t>(k)];
    a_ik.row(k) = s.arm_ik_rad.transpose();
    a_sent.row(k) = s.arm_sent_rad.transpose();
    a_meas.row(k) = s.arm_meas_rad.transpose();
    w_ik.row(k) = s.wrist_ik.head<2>().transpose();
    w_sent.row(k) = s.wrist_sent.head<2>().transpose();
    w_meas.row(k) = s.wrist_meas.head<2>().transpose();
  }
  LagReport r;
  r.arm_from_ik = estimate_lag(a_ik, a_meas, period_s, max_lag_samples);
  r.wrist_from_ik = estimate_lag(w_ik, w_meas, period_s, max_lag_samples);
  r.arm_from_sent = estimate_lag(a_sent, a_meas, period_s, max_lag_samples);
  r.wrist_from_sent = estimate_lag(w_sent, w_meas, period_s, max_lag_samples);
  return r;
}

void LimitCounter::start(const LockstepRig& rig) {
  teleop_ = 0;
  by_reason_.fill(0);
  limited0_ = rig.core().fri_client().guard_counters().limited;
  refused0_ = rig.core().fri_client().guard_counters().refused;
}

void LimitCounter::add(const LockstepRig& rig) {
  const std::uint32_t mask = ~((1u << static_cast<unsigned>(teleop::Reason::kRateLimitPosition)) - 1u) &
                             ~(1u << static_cast<unsigned>(teleop::Reason::kGripperLimit));
  const std::uint32_t acted = rig.out().teleop.reasons.bits & mask;
  if (acted != 0) ++teleop_;
  for (std::size_t k = 0; k < by_reason_.size(); ++k) by_reason_[k] += (acted >> k) & 1u;
}

std::string LimitCounter::teleop_limited_by() const {
  std::string out;
  for (std::size_t k = 0; k < by_reason_.size(); ++k) {
    if (by_reason_[k] == 0) continue;
    if (!out.empty()) out += ' ';
    out += fmt::format("{}={}", teleop::to_string(static_cast<teleop::Reason>(k)), by_reason_[k]);
  }
  return out;
}

std::uint64_t LimitCounter::arm_limited(const LockstepRig& rig) const {
  return rig.core().fri_client().guard_counters().limited - limited0_;
}

std::uint64_t LimitCounter::arm_refused(const LockstepRig& rig) const {
  return rig.core().fri_client().guard_counters().refused - refused0_;
}

bool write_samples_csv(const std::string& path, const std::vector<Sample>& samples, int decimation) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) return false;
  std::fprintf(f.get(),
               "t_s,cmd_x_mm,cmd_y_mm,cmd_z_mm,exec_x_mm,exec_y_mm,exec_z_mm,daemon_x_mm,daemon_y_mm,daemon_z_mm,"
               "orientation_error_deg,gamma_cmd_deg,wx_ik_deg,wy_ik_deg,wx_sent_deg,wy_sent_deg,wx_meas_deg,wy_meas_deg\n");
  const std::size_t step = static_cast<std::size_t>(decimation < 1 ? 1 : decimation);
  for (std::size_t k = 0; k < samples.size(); k += step) {
    const Sample& s = samples[k];
    std::fprintf(f.get(),
                 "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n", s.t_s,
                 s.tip_cmd_m.x() * 1e3, s.tip_cmd_m.y() * 1e3, s.tip_cmd_m.z() * 1e3, s.tip_exec_m.x() * 1e3,
                 s.tip_exec_m.y() * 1e3, s.tip_exec_m.z() * 1e3, s.tip_daemon_m.x() * 1e3, s.tip_daemon_m.y() * 1e3,
                 s.tip_daemon_m.z() * 1e3, s.orientation_error_rad * kRadToDeg, s.gamma_cmd_rad * kRadToDeg,
                 s.wrist_ik.x() * kRadToDeg, s.wrist_ik.y() * kRadToDeg, s.wrist_sent.x() * kRadToDeg,
                 s.wrist_sent.y() * kRadToDeg, s.wrist_meas.x() * kRadToDeg, s.wrist_meas.y() * kRadToDeg);
  }
  return std::fflush(f.get()) == 0 && !std::ferror(f.get());
}

}  // namespace laprob::experiments
