#pragma once
// A lockstep rig for the pipeline: a master that the test moves, a perfect robot (the tool is
// where the last target was), simulated time at 1 kHz.

#include <Eigen/Geometry>
#include <cstdint>

#include "laprob/common/vlri.hpp"
#include "laprob/teleop/pipeline.hpp"

namespace laprob::teleop::test {

/// The vlri home pose at depth rho (tip in the trocar frame).
inline Eigen::Isometry3d home_tool(double rho_m = 0.10, const vlri::Config& c = default_teleop_instrument()) {
  vlri::Joints q;
  q.rho_m = rho_m;
  return vlri::forward_kinematics(c, q);
}

/// The handle orientation that maps exactly onto `tool` (zero misalignment).
inline Eigen::Quaterniond aligned_handle(const Config& cfg, const Eigen::Isometry3d& tool) {
  return Eigen::Quaterniond(cfg.R_trocar_master.transpose() * tool.linear() * cfg.R_handle_tool.transpose())
      .normalized();
}

inline double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::Quaterniond(a).angularDistance(Eigen::Quaterniond(b));
}

struct Rig {
  explicit Rig(const Config& c = {}, const Eigen::Isometry3d& tool0 = home_tool()) : pipeline(c), tool(tool0) {
    master.buttons = buttons::kOperatorPresent;
    master.q_master_handle = aligned_handle(c, tool0);
  }

  /// One cycle: a fresh sample (unless `send` is false), the perfect robot follows the target.
  const Output& step(bool send = true) {
    if (send) {
      MasterSample s;
      s.reading = master;
      s.sequence = sequence++;
      s.rx_time_s = t_s;
      sample = s;
    }
    Input in;
    in.t_s = t_s;
    in.enable = enable;
    in.master = sample;
    if (tool_known) in.T_trocar_tool_measured = tool;
    result = pipeline.update(in, out);
    if (out.target_valid) tool = out.T_trocar_tip_target;
    t_s += pipeline.config().period_s;
    return out;
  }
  /// Runs n cycles.
  const Output& run(int n, bool send = true) {
    for (int i = 0; i < n; ++i) step(send);
    return out;
  }
  /// Engages: one cycle with an aligned master, then settles.
  void engage_and_settle(int cycles = 300) { run(cycles); }

  /// Puts the handle where the current offsets map it onto `tip` (valid while engaged).
  void set_master_for_tip(const Eigen::Isometry3d& tip) {
    const Config& c = pipeline.config();
    const State& st = pipeline.state();
    master.p_master_handle_m =
        c.R_trocar_master.transpose() * (tip.translation() - st.p_offset_trocar_m) / c.position_scale;
    master.q_master_handle = Eigen::Quaterniond(c.R_trocar_master.transpose() * st.R_offset_trocar.transpose() *
                                                tip.linear() * c.R_handle_tool.transpose())
                                 .normalized();
  }

  void press(std::uint32_t b) { master.buttons |= b; }
  void release(std::uint32_t b) { master.buttons &= ~b; }

  Pipeline pipeline;
  Eigen::Isometry3d tool;
  MasterReading master;
  std::optional<MasterSample> sample;
  Output out;
  Result result = Result::kOk;
  double t_s = 0.0;
  std::uint32_t sequence = 0;
  bool enable = true;
  bool tool_known = true;
};

}  // namespace laprob::teleop::test
