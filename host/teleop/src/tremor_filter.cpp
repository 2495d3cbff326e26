#include "laprob/teleop/tremor_filter.hpp"

#include <cmath>
#include <complex>

namespace laprob::teleop {
namespace {
constexpr double kTwoPi = 6.283185307179586;
}

void reset_filter(TremorFilterState& state, const Eigen::Isometry3d& pose) {
  state.p_stage1_m = state.p_stage2_m = pose.translation();
  state.q_stage1 = state.q_stage2 = Eigen::Quaterniond(pose.linear()).normalized();
}

double stage_factor(const TremorFilterConfig& cfg) {
  return 1.0 - std::exp(-kTwoPi * cfg.cutoff_Hz * cfg.period_s);
}

Eigen::Isometry3d filter(const TremorFilterConfig& cfg, TremorFilterState& state, const Eigen::Isometry3d& input) {
  if (!cfg.enabled) {
    reset_filter(state, input);
    return input;
  }
  const double a = stage_factor(cfg);
  const Eigen::Quaterniond q_in = Eigen::Quaterniond(input.linear()).normalized();
  state.p_stage1_m += a * (input.translation() - state.p_stage1_m);
  state.p_stage2_m += a * (state.p_stage1_m - state.p_stage2_m);
  // slerp takes the shorter arc, so the quaternion sign of the input does not matter.
  state.q_stage1 = state.q_stage1.slerp(a, q_in).normalized();
  state.q_stage2 = state.q_stage2.slerp(a, state.q_stage1).normalized();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = state.q_stage2.toRotationMatrix();
  out.translation() = state.p_stage2_m;
  return out;
}

double gain(const TremorFilterConfig& cfg, double frequency_Hz) {
  if (!cfg.enabled) return 1.0;
  const double a = stage_factor(cfg);
  const std::complex<double> z_inv = std::polar(1.0, -kTwoPi * frequency_Hz * cfg.period_s);
  const double stage = a / std::abs(1.0 - (1.0 - a) * z_inv);
  return stage * stage;
}

}  // namespace laprob::teleop
